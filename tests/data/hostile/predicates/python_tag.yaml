relations:
  - name: is_near
    kinds: [cube, cube]
    conditions:
      - {measure: xy_distance, enter: !!python/object/apply:os.system ['true'], exit: 0.10}
