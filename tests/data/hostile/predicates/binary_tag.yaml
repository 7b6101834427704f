relations:
  - name: is_near
    kinds: [cube, cube]
    conditions:
      - {measure: xy_distance, enter: !!binary aGVsbG8=, exit: 0.10}
