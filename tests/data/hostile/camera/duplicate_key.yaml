# onedemo camera model: intrinsics (pixels), distortion (OpenCV), camera2world pose [x y z qx qy qz qw]
format: onedemo-camera
version: 1
width: 1280
height: 720
camera_matrix:
- [880.8844291015511, 0.0, 639.5]
- [0.0, 880.8844291015511, 359.5]
- [0.0, 0.0, 1.0]
distortion: [0.0, 0.0, 0.0, 0.0, 0.0]
camera2world: [0.4, -0.5, 0.65, -0.9238795325112868, -0.0, -0.0, 0.3826834323650898]
width: 1280
