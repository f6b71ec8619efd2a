# Machine-readable layout of the giwc_planner contact-sequence encoding, version 1.
# Human-readable definition: msg_defs/ContactSequence.md. test/test_encoding.py checks this
# file against the constants of giwc_planner/encoding.py (stamps.py, pose_arrays.py) and the
# tables of the .md file.
format: giwc_planner/contact_sequence
version: 1
magic: 1195988803          # ASCII 'GIWC' read as a big-endian integer
topics:
  poses: contact_sequence            # geometry_msgs/PoseArray
  dims: contact_sequence/dims        # std_msgs/Float64MultiArray
header_size: 15                      # = layout.data_offset
header_slots:
  - {index: 0, name: magic, unit: '-', integer: true}
  - {index: 1, name: version, unit: '-', integer: true}
  - {index: 2, name: header_size, unit: '-', integer: true}
  - {index: 3, name: field_count, unit: '-', integer: true}
  - {index: 4, name: stamp_sec, unit: s, integer: true}
  - {index: 5, name: stamp_nanosec, unit: ns, integer: true}
  - {index: 6, name: surface_count, unit: '-', integer: true}
  - {index: 7, name: goal_x, unit: m, integer: false}
  - {index: 8, name: goal_y, unit: m, integer: false}
  - {index: 9, name: goal_z, unit: m, integer: false}
  - {index: 10, name: has_start, unit: '-', integer: true}
  - {index: 11, name: start_x, unit: m, integer: false}
  - {index: 12, name: start_y, unit: m, integer: false}
  - {index: 13, name: start_z, unit: m, integer: false}
  - {index: 14, name: friction_model, unit: '-', integer: true}
dims:
  - {index: 0, label: surfaces, size: n, stride: n*F}
  - {index: 1, label: 'length,width,mu,t_on,t_off', size: F, stride: F}
surface_fields:
  - {name: length, unit: m}
  - {name: width, unit: m}
  - {name: mu, unit: '-'}
  - {name: t_on, unit: s}
  - {name: t_off, unit: s}
friction_models: {outer: 0, inner: 1}
limits:
  max_surfaces_default: 32           # = PlannerSettings.max_surfaces (planner parameter)
  max_stamp_sec: 2147483647          # int32 stamp_sec
  max_nanosec: 999999999             # canonical stamps only: nanosec < 1e9
  quaternion_norm_tolerance: 0.001
  max_coordinate_m: 10000.0          # |x| of every position, goal and start coordinate
  max_time_s: 86400.0                # t_on, t_off in [0, 86400] s (one day)
  max_mu: 10.0                       # mu in (0, 10]
  max_surface_size_m: 10.0           # length, width in (0, 10] m
  max_fields: 64                     # names in the dim[1] label
  max_label_length: 1024             # characters of the dim[1] label
  max_layout_dims: 8                 # len(layout.dim) accepted before decoding (v1: 2)
  max_data_values: header_size + max_surfaces * max_fields   # len(data) before decoding
pairer_defaults:
  timeout_s: 2.0
  capacity: 8
  order_window_s: 10.0
