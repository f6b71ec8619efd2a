name: box
description: >-
  Getting onto a box (seed section 3.6): a 0.55 m high box whose front face is 0.1 m ahead
  of the toes (y = 0.22 m, 0.6 m deep). The robot leans forward and puts a hand on the box
  top at t = 1 s, steps onto the box with the right foot (1.3 s to 2 s) then the left (2.3
  s to 3 s), and stands above its feet on the box with the hand still in front of them,
  which helps to decelerate.
start: [0.0, 0.0, 0.7]
goal: [0.0, 0.4, 1.2]
planner:
  dt: 0.1
  height_bounds: [0.4, 0.7]
contact_defaults: {length: 0.24, width: 0.18, mu: 0.65, friction_model: outer}
contacts:
  - {name: right_0, center: [0.12, 0.0, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 0.0, t_off: 1.3}
  - {name: left_0, center: [-0.12, 0.0, 0.0], rpy_deg: [0.0, 0.0, 90.0], t_on: 0.0, t_off: 2.3}
  - {name: hand, center: [0.0, 0.65, 0.55], rpy_deg: [0.0, 0.0, 90.0], t_on: 1.0, t_off: 4.0, length: 0.18}
  - {name: right_1, center: [0.12, 0.4, 0.55], rpy_deg: [0.0, 0.0, 90.0], t_on: 2.0, t_off: 4.0}
  - {name: left_1, center: [-0.12, 0.4, 0.55], rpy_deg: [0.0, 0.0, 90.0], t_on: 3.0, t_off: 4.0}
