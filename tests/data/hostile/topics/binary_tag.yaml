world_frame: world
rate_hz: !!binary aGVsbG8=
gripper_topic: /gripper/closed
events_topic: /demo/buttons
objects:
  - name: gripper
    class: gripper
    frame: tool0
  - name: yellow
    class: cube
    size: [0.05, 0.05, 0.05]
    topic: /yellow/pose
  - {name: spot_1, class: spot, size: [0.08, 0.08, 0.0], pose: [0.4, 0.1, 0.0, 0, 0, 0, 1]}
