relations:
  - name: is_near
    kinds: [cube, cube]
    conditions:
      - {measure: xy_distance, enter: .nan, exit: 0.10}
