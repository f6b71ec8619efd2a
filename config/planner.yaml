# Parameters of planner_node (ros2 run giwc_planner planner_node --ros-args --params-file
# config/planner.yaml). Every value here is also the built-in default; see
# giwc_planner/settings.py for units and ranges. giwc-plan reads the same file (--params).
/**:
  ros__parameters:
    # Robot and physics
    mass: 50.0                      # [kg] (seed Table 1), in (0, 1e4]
    gravity: [0.0, 0.0, -9.81]      # [m/s^2], planning frame; norm in [0.1, 100]
    # Problem
    dt: 0.1                         # [s] explicit Euler step, in [1e-3, 1]
    height_bounds: [0.4, 0.7]       # [m] CoM band above the lowest active contact, in [-10, 10]
    nominal_height: 0.7             # [m] default start above the lowest contact, in (0, 10]
    formulation: auto               # auto (span, no row at force closure) | face | contact_wrench | span
    positive_velocity_axis: [0.0, 0.0, 0.0]  # zero: none; else v . axis >= 0 every step
    allow_flight: false
    cop_margin: 0.0                 # [m] CoP kept this far from every contact edge, in [0, 5]
    friction_margin: 0.0            # [-] the problem uses mu (1 - friction_margin), in [0, 1)
    cone_arithmetic: auto           # auto | float | exact
    # Limits: one hostile message cannot take the CPU or memory hostage
    max_surfaces: 32                # surfaces (and poses) per sequence, in [1, 256]
    max_steps: 600                  # horizon [steps], in [1, 100000]; max_steps * dt <= 86400 s
    # IPOPT
    max_iter: 500                   # in [1, 100000]
    max_wall_time: 10.0             # [s] per solve, in (0, 3600]
    tol: 1.0e-6                     # in (0, 1)
    constraint_tolerance: 1.0e-5    # largest violation in a returned plan, in (0, 1)
    linear_solver: mumps            # mumps | ma27 | ma57 | ma77 | ma86 | ma97 | pardiso | spral,
                                    # only those this IPOPT build loads (probed once)
    mu_strategy: monotone           # monotone | adaptive
    mu_init: 1.0e-2                 # initial barrier parameter (IPOPT's default: 0.1), (0, 1e3]
    min_refinement_steps: 0         # refine only when a residual asks (IPOPT: 1), in [0, 10]
    alpha_for_y: full               # multiplier step size (IPOPT's default: primal)
    mumps_pivot_order: 0            # 0 AMD (fastest here), 6 QAMD, 7 automatic (default)
    mumps_scaling: 0                # 0 none (the problem is scaled), 77 automatic (default)
    mumps_permuting_scaling: 0      # 0 none (1.1-1.8x faster here), 7 automatic (default)
    expect_infeasible_problem: true # detect infeasible problems early (IPOPT's default: no)
    warm_start: true
    # Independent contact-force check of every step before a plan is published
    verify: true
    verify_tolerance: 1.0e-6        # [body weights] largest residual accepted, (0, 0.1]
    # Node only
    frame_id: world                 # planning frame: incoming PoseArrays must use it
    record: true                    # record every run to MCAP
    record_dir: giwc_recordings     # [path] bag directories are created here
    pairing_timeout: 2.0            # [s] an unpaired poses/dims half expires after this
    com_state_timeout: 0.5          # [s] com_state older than this is ignored
    # Topic names (relative: they follow the node namespace; remapping works as well)
    topics:
      contact_sequence: contact_sequence
      contact_sequence_dims: contact_sequence/dims
      com_state: com_state
      com_path: com_path
      com_trajectory: com_trajectory
      contact_markers: contact_markers
      planner_status: planner_status
    # Online re-planning (giwc_planner.online.OnlinePlanner)
    horizon: 0.0                    # [s] receding-horizon window; 0: re-plan to the end
