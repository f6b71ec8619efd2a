name: flat_sinusoidal
description: >-
  Flat walk whose footsteps follow the sinusoid x = 0.25 sin(2 pi y / 2.4) in the x-y
  plane, going around two obstacles imagined at (-0.3, 0.6) and (0.3, 1.8) that make the
  straight walk impossible (seed section 3.1). Feet are yawed along the path tangent, 0.12
  m either side of it; 0.3 m steps along y; Table 1 timing.
start: [0.0, 0.0, 0.7]
goal: [0.0, 2.4, 0.7]
planner:
  dt: 0.1
  height_bounds: [0.4, 0.7]
contact_defaults: {length: 0.24, width: 0.18, mu: 0.65, friction_model: outer}
contacts:
  - {name: right_0, center: [0.1004, -0.0657, 0.0], rpy_deg: [0.0, 0.0, 56.8], t_on: 0.0, t_off: 0.3}
  - {name: left_0, center: [-0.1004, 0.0657, 0.0], rpy_deg: [0.0, 0.0, 56.8], t_on: 0.0, t_off: 1.3}
  - {name: right_1, center: [0.2857, 0.2496, 0.0], rpy_deg: [0.0, 0.0, 65.17], t_on: 1.0, t_off: 2.3}
  - {name: left_1, center: [0.13, 0.6, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 2.0, t_off: 3.3}
  - {name: right_2, center: [0.2857, 0.9504, 0.0], rpy_deg: [0.0, 0.0, 114.83], t_on: 3.0, t_off: 4.3}
  - {name: left_2, center: [-0.1004, 1.1343, 0.0], rpy_deg: [0.0, 0.0, 123.2], t_on: 4.0, t_off: 5.3}
  - {name: right_3, center: [-0.0679, 1.5504, 0.0], rpy_deg: [0.0, 0.0, 114.83], t_on: 5.0, t_off: 6.3}
  - {name: left_3, center: [-0.37, 1.8, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 6.0, t_off: 7.3}
  - {name: right_4, center: [-0.0679, 2.0496, 0.0], rpy_deg: [0.0, 0.0, 65.17], t_on: 7.0, t_off: 8.3}
  - {name: left_4, center: [-0.1004, 2.4657, 0.0], rpy_deg: [0.0, 0.0, 56.8], t_on: 8.0, t_off: 9.3}
  - {name: right_5, center: [0.1004, 2.3343, 0.0], rpy_deg: [0.0, 0.0, 56.8], t_on: 9.0, t_off: 9.3}
