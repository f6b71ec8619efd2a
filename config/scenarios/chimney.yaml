name: chimney
description: >-
  Walking through a narrow corridor (not in the seed): the flat walk of flat_straight
  between two vertical walls at x = +-0.45 m. The left hand presses the left wall from 1.0
  s to 4.0 s and the right hand the right wall from 1.3 s to 3.7 s, so the sequence mixes
  pointed stances (feet, feet and one hand) with force-closure ones (both hands squeezing
  the walls: any wrench can be resisted, the GIWC is all of R^6).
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
  - {name: left_hand, center: [-0.45, 0.6, 1.0], rpy_deg: [0.0, 90.0, 0.0], t_on: 1.0, t_off: 4.0, length: 0.18, mu: 0.8}
  - {name: right_hand, center: [0.45, 0.7, 1.0], rpy_deg: [0.0, -90.0, 0.0], t_on: 1.3, t_off: 3.7, length: 0.18, mu: 0.8}
