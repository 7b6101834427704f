a: &a ["lol", "lol", "lol", "lol"]
b: &b [*a, *a, *a, *a]
c: &c [*b, *b, *b, *b]
dictionary: DICT_4X4_50
marker_length: 0.04
table_z: 0.0
objects:
  - name: gripper
    class: gripper
    markers:
      - {id: 0, length: 0.05, marker2object: [0.0, -0.06, -0.08, 1, 0, 0, 0]}
  - name: yellow
    class: cube
    size: [0.05, 0.05, 0.05]
    markers:
      - {id: 1, marker2object: [0, 0, 0.025, 0, 0, 0, 1]}
  - {name: spot_1, class: spot, size: [0.08, 0.08, 0.0], pose: [0.40, -0.15, 0.0, 0, 0, 0, 1]}
