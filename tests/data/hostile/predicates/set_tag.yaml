relations:
  - name: is_near
    kinds: [cube, cube]
    conditions:
      - {measure: xy_distance, enter: !!set {a, b}, exit: 0.10}
