# The built-in cell: the paper's Doosan M0609 with a parallel gripper on two digital outputs.
# Units: metres, seconds, degrees for angular limits. See docs/formats.md, "The cell configuration".
format: onedemo-cell
version: 1
robot:
  model: m0609
tcp:
  name: onedemo_tcp
  offset: [0.0, 0.0, 0.15, 0.0, 0.0, 0.0, 1.0]
gripper:
  close: {output: 1, active: high}
  open: {output: 2, active: high}
  settle_s: 0.5
limits:
  linear_speed_m_s: 0.4
  angular_speed_deg_s: 180.0
  linear_acceleration_m_s2: 1.0
  angular_acceleration_deg_s2: 360.0
workspace:
  min: [-1.0, -1.0, -0.1]
  max: [1.0, 1.0, 1.5]
