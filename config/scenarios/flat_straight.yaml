name: flat_straight
description: >-
  Straight walk on flat ground along +y (seed section 3.1): 0.3 m steps, the last two
  steps shortened to 0.2 m so both feet end side by side at y = 1.7 m; single support 0.7
  s, double support 0.3 s (Table 1), starting and ending in double support.
start: [0.0, 0.0, 0.7]
goal: [0.0, 1.7, 0.7]
planner:
  dt: 0.1
  height_bounds: [0.4, 0.7]
contact_defaults: {length: 0.24, width: 0.18, mu: 0.65, friction_model: outer}
contacts:
  - {name: right_0, center: [0.12, 0.0, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 0.0, t_off: 0.3}
  - {name: left_0, center: [-0.12, 0.0, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 0.0, t_off: 1.3}
  - {name: right_1, center: [0.12, 0.3, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 1.0, t_off: 2.3}
  - {name: left_1, center: [-0.12, 0.6, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 2.0, t_off: 3.3}
  - {name: right_2, center: [0.12, 0.9, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 3.0, t_off: 4.3}
  - {name: left_2, center: [-0.12, 1.2, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 4.0, t_off: 5.3}
  - {name: right_3, center: [0.12, 1.5, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 5.0, t_off: 6.3}
  - {name: left_3, center: [-0.12, 1.7, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 6.0, t_off: 7.3}
  - {name: right_4, center: [0.12, 1.7, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 7.0, t_off: 7.3}
