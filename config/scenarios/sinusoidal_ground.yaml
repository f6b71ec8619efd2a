name: sinusoidal_ground
description: >-
  Straight walk of section 3.1 on the sinusoidal ground z = 0.4 cos(2 pi y / 3.6) - 0.4
  (seed section 3.3, eq. 13): each foot lies on the plane tangent to the wave at its
  center. mu is raised from 0.65 to 0.75 because the slope reaches atan(0.698) = 34.9 deg
  near y = 0.9 m, steeper than atan(0.65) = 33.0 deg, so a foot standing there could not
  hold the robot at rest with mu = 0.65; every 0.3 m footstep grid puts a foot in that
  region.
start: [0.0, 0.0, 0.7]
goal: [0.0, 1.7, -0.1439]
planner:
  dt: 0.1
  height_bounds: [0.4, 0.7]
contact_defaults: {length: 0.24, width: 0.18, mu: 0.75, friction_model: outer}
contacts:
  - {name: right_0, center: [0.12, 0.0, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 0.0, t_off: 0.3}
  - {name: left_0, center: [-0.12, 0.0, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 0.0, t_off: 1.3}
  - {name: right_1, center: [0.12, 0.3, -0.0536], rpy_deg: [0.0, 19.24, 90.0], t_on: 1.0, t_off: 2.3}
  - {name: left_1, center: [-0.12, 0.6, -0.2], rpy_deg: [0.0, 31.16, 90.0], t_on: 2.0, t_off: 3.3}
  - {name: right_2, center: [0.12, 0.9, -0.4], rpy_deg: [0.0, 34.92, 90.0], t_on: 3.0, t_off: 4.3}
  - {name: left_2, center: [-0.12, 1.2, -0.6], rpy_deg: [0.0, 31.16, 90.0], t_on: 4.0, t_off: 5.3}
  - {name: right_3, center: [0.12, 1.5, -0.7464], rpy_deg: [0.0, 19.24, 90.0], t_on: 5.0, t_off: 6.3}
  - {name: left_3, center: [-0.12, 1.7, -0.7939], rpy_deg: [0.0, 6.91, 90.0], t_on: 6.0, t_off: 7.3}
  - {name: right_4, center: [0.12, 1.7, -0.7939], rpy_deg: [0.0, 6.91, 90.0], t_on: 7.0, t_off: 7.3}
