name: stairs
description: >-
  Walk up stairs with a 0.3 m run and 0.1 m rise, one tread per footstep, from [0, 0, 0.7]
  to [0, 1.7, 1.3] (seed section 3.4), 1 s per step (single support 0.7 s, double support
  0.3 s). Tread i is centered at y = 0.3 i m, z = 0.1 i m; both feet end on tread 6.
start: [0.0, 0.0, 0.7]
goal: [0.0, 1.7, 1.3]
planner:
  dt: 0.1
  height_bounds: [0.4, 0.7]
contact_defaults: {length: 0.24, width: 0.18, mu: 0.65, friction_model: outer}
contacts:
  - {name: right_0, center: [0.12, 0.0, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 0.0, t_off: 0.3}
  - {name: left_0, center: [-0.12, 0.0, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 0.0, t_off: 1.3}
  - {name: right_1, center: [0.12, 0.3, 0.1], rpy_deg: [0.0, 0.0, 90.0], t_on: 1.0, t_off: 2.3}
  - {name: left_1, center: [-0.12, 0.6, 0.2], rpy_deg: [0.0, 0.0, 90.0], t_on: 2.0, t_off: 3.3}
  - {name: right_2, center: [0.12, 0.9, 0.3], rpy_deg: [0.0, 0.0, 90.0], t_on: 3.0, t_off: 4.3}
  - {name: left_2, center: [-0.12, 1.2, 0.4], rpy_deg: [0.0, 0.0, 90.0], t_on: 4.0, t_off: 5.3}
  - {name: right_3, center: [0.12, 1.5, 0.5], rpy_deg: [0.0, 0.0, 90.0], t_on: 5.0, t_off: 6.3}
  - {name: left_3, center: [-0.12, 1.8, 0.6], rpy_deg: [0.0, 0.0, 90.0], t_on: 6.0, t_off: 7.3}
  - {name: right_4, center: [0.12, 1.8, 0.6], rpy_deg: [0.0, 0.0, 90.0], t_on: 7.0, t_off: 7.3}
