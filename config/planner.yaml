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
    # Online re-planning (giwc_planner.online.OnlinePlanner)
    horizon: 0.0                    # [s] receding-horizon window, in [0, 86400]; 0: to the end
    # Node only (giwc_planner/ros/parameters.py; ro: read-only, set at start-up)
    frame_id: world                 # planning frame: poses and com_state must be in it
    record: true                    # record every sequence and its plans to MCAP
    record_dir: giwc_recordings     # ro [path] one bag directory per sequence
    record_max_bytes: 2147483648    # ro [bytes] all bags of record_dir; oldest removed; 0: no bound
    record_max_bags: 1000           # ro number of bags of record_dir; oldest removed; 0: no bound
    record_split_bytes: 67108864    # ro [bytes] a bag goes on in a new .mcap file; 0: no split
    record_max_message_bytes: 1048576  # ro [bytes] larger inputs are recorded as an excerpt
    record_excerpt_bytes: 256       # ro [bytes] payload kept in an excerpt, in [0, 4096]
    pairing_timeout: 5.0            # [s] an unpaired poses/dims half expires, in [0.01, 3600]
    com_state_timeout: 0.5          # [s] older com_state (stamp or receipt) unused, [0.001, 60]
    replan_rate: 0.0                # [Hz] periodic re-plans from com_state, [0, 1000]; 0: off
    replan_lead: 0.0                # [s] a re-plan starts at the first step after now + lead
    plan_timeout: 30.0              # [s] limit on one whole plan; the process is replaced
    plan_memory_limit: 2147483648   # ro [bytes] address space of the planning process; 0: none
    diagnostics_period: 1.0         # [s] summary on /diagnostics, in [0, 3600]; 0: events only
    # Topic names are not parameters: remap them (ros2 run ... --ros-args -r com_path:=plan).
    # QoS: qos_overrides./<topic>.<publisher|subscription>.<history|depth|reliability>.
