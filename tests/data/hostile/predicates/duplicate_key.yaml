relations:
  - name: is_near
    kinds: [cube, cube]
    conditions:
      - {measure: xy_distance, enter: 0.08, exit: 0.10}
relations: []
