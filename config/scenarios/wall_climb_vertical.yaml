name: wall_climb_vertical
description: >-
  Wall climbing of section 3.5 with truly vertical walls at x = +-0.3 m (the seed could
  not use vertical surfaces). The normals are horizontal, so the robot holds itself by
  pushing outwards on both walls and friction carries the weight: with contacts facing
  each other on the two walls the normal forces cancel and can grow until friction bears
  the weight, so every stance is statically feasible with mu = 0.65 (in this model for any
  mu > 0, since contact forces are unbounded; a real robot is limited by how hard it can
  squeeze). Same moves and height bounds as wall_climb.
start: [0.0, 0.05, 0.85]
goal: [0.0, 0.25, 1.25]
planner:
  dt: 0.1
  height_bounds: [0.6, 0.7]
contact_defaults: {length: 0.24, width: 0.18, mu: 0.65, friction_model: outer}
contacts:
  - {name: left_foot_0, center: [-0.3, 0.0, 0.3], rpy_deg: [0.0, 90.0, 0.0], t_on: 0.0, t_off: 2.3}
  - {name: left_hand_0, center: [-0.3, 0.2, 1.0], rpy_deg: [0.0, 90.0, 0.0], t_on: 0.0, t_off: 1.3, length: 0.18}
  - {name: right_foot_0, center: [0.3, -0.1, 0.2], rpy_deg: [0.0, -90.0, 0.0], t_on: 0.0, t_off: 0.3}
  - {name: right_hand_0, center: [0.3, 0.1, 1.0], rpy_deg: [0.0, -90.0, 0.0], t_on: 0.0, t_off: 3.3, length: 0.18}
  - {name: right_foot_1, center: [0.3, 0.0, 0.4], rpy_deg: [0.0, -90.0, 0.0], t_on: 1.0, t_off: 4.3}
  - {name: left_hand_1, center: [-0.3, 0.3, 1.2], rpy_deg: [0.0, 90.0, 0.0], t_on: 2.0, t_off: 5.3, length: 0.18}
  - {name: left_foot_1, center: [-0.3, 0.1, 0.5], rpy_deg: [0.0, 90.0, 0.0], t_on: 3.0, t_off: 6.3}
  - {name: right_hand_1, center: [0.3, 0.2, 1.2], rpy_deg: [0.0, -90.0, 0.0], t_on: 4.0, t_off: 7.3, length: 0.18}
  - {name: right_foot_2, center: [0.3, 0.1, 0.6], rpy_deg: [0.0, -90.0, 0.0], t_on: 5.0, t_off: 8.3}
  - {name: left_hand_2, center: [-0.3, 0.4, 1.4], rpy_deg: [0.0, 90.0, 0.0], t_on: 6.0, t_off: 8.3, length: 0.18}
  - {name: left_foot_2, center: [-0.3, 0.2, 0.7], rpy_deg: [0.0, 90.0, 0.0], t_on: 7.0, t_off: 8.3}
  - {name: right_hand_2, center: [0.3, 0.3, 1.4], rpy_deg: [0.0, -90.0, 0.0], t_on: 8.0, t_off: 8.3, length: 0.18}
