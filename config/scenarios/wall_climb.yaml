name: wall_climb
description: >-
  Climbing between two facing walls inclined 60 deg to the horizontal, as in the seed
  (section 3.5): the walls open upwards (x = +-(0.1 + z / tan 60) m) so the normals point
  inwards and up. Both feet and both hands start on the walls; one contact at a time is
  released (0.7 s) and re-placed 0.2 m higher and 0.1 m further along y (0.3 s of full
  support), in the order right foot, left hand, left foot, right hand, twice. The feet
  start staggered by 0.1 m in height so the lowest contact rises by 0.1 m at a time.
  Height bounds [z_floor + 0.6, z_floor + 0.7] as in the seed.
start: [0.0, 0.05, 0.85]
goal: [0.0, 0.25, 1.25]
planner:
  dt: 0.1
  height_bounds: [0.6, 0.7]
contact_defaults: {length: 0.24, width: 0.18, mu: 0.65, friction_model: outer}
contacts:
  - {name: left_foot_0, center: [-0.2732, 0.0, 0.3], rpy_deg: [0.0, 60.0, 0.0], t_on: 0.0, t_off: 2.3}
  - {name: left_hand_0, center: [-0.6774, 0.2, 1.0], rpy_deg: [0.0, 60.0, 0.0], t_on: 0.0, t_off: 1.3, length: 0.18}
  - {name: right_foot_0, center: [0.2155, -0.1, 0.2], rpy_deg: [0.0, -60.0, 0.0], t_on: 0.0, t_off: 0.3}
  - {name: right_hand_0, center: [0.6774, 0.1, 1.0], rpy_deg: [0.0, -60.0, 0.0], t_on: 0.0, t_off: 3.3, length: 0.18}
  - {name: right_foot_1, center: [0.3309, 0.0, 0.4], rpy_deg: [0.0, -60.0, 0.0], t_on: 1.0, t_off: 4.3}
  - {name: left_hand_1, center: [-0.7928, 0.3, 1.2], rpy_deg: [0.0, 60.0, 0.0], t_on: 2.0, t_off: 5.3, length: 0.18}
  - {name: left_foot_1, center: [-0.3887, 0.1, 0.5], rpy_deg: [0.0, 60.0, 0.0], t_on: 3.0, t_off: 6.3}
  - {name: right_hand_1, center: [0.7928, 0.2, 1.2], rpy_deg: [0.0, -60.0, 0.0], t_on: 4.0, t_off: 7.3, length: 0.18}
  - {name: right_foot_2, center: [0.4464, 0.1, 0.6], rpy_deg: [0.0, -60.0, 0.0], t_on: 5.0, t_off: 8.3}
  - {name: left_hand_2, center: [-0.9083, 0.4, 1.4], rpy_deg: [0.0, 60.0, 0.0], t_on: 6.0, t_off: 8.3, length: 0.18}
  - {name: left_foot_2, center: [-0.5041, 0.2, 0.7], rpy_deg: [0.0, 60.0, 0.0], t_on: 7.0, t_off: 8.3}
  - {name: right_hand_2, center: [0.9083, 0.3, 1.4], rpy_deg: [0.0, -60.0, 0.0], t_on: 8.0, t_off: 8.3, length: 0.18}
