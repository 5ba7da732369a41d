# Grasp parameters for TIAGo's parallel-jaw gripper with load-cell fingertips (the paper's
# platform). Units are SI: N, m, s. Load it with parametersFromYamlFile(); every key is a field
# of GraspParameters (tactile_grasp_controller/core/parameters.h), unknown keys are errors.

base_link: gripper_link                 # frame every vector is expressed in
joints: [gripper_left_finger_joint, gripper_right_finger_joint]
# The sensor frames are links of urdf/tiago_tactile_gripper.urdf (the fake gripper). A real
# TIAGo's stock description has no such links: launch/tiago_tactile_gripper.launch replaces
# `sensors` by config/tiago_gripper_stock_urdf.yaml (parent finger links and origins).
sensors:
  - name: left                          # name in the tactile message
    frame: gripper_left_fingertip_sensor_link
    normal_axis: [0, -1, 0]             # unit vector in the sensor frame, into the object
    goal_force: 1.0                     # N, target normal force in phase III
    max_force: 8.0                      # N, never exceeded: goals clamp, forces above back off
  - name: right
    frame: gripper_right_fingertip_sensor_link
    normal_axis: [0, 1, 0]
    goal_force: 1.0
    max_force: 8.0

# Force control, eqs. (3)-(4); adjustable at run time.
kp: 1.9                  # 1, proportional gain (paper)
ki: 6.2                  # 1/s, integral gain (paper: 3.2; experiment 3 also 3.1 and 6.2); 6.2 with delay_compensation
stiffness: 1000.0        # N/m, object stiffness k: styrofoam 800, tape roll 1000, glass 2500
noise_threshold: 0.21    # N, f_theta: contact above it (paper, from Table I's maxima)
mode: finish             # finish: succeed once settled on the goals; hold: hold until told

# Contact detection. First touch by a CUSUM (beyond the paper; `threshold` is the paper's one
# sample above noise_threshold): its drift and threshold are derived from the noise and the
# false-alarm budget, see README "How the controller decides".
contact_detection: cusum       # cusum or threshold
noise_sigma: 0.045             # N, long-run standard deviation of one sensor's noise (calibration)
contact_min_force: 0.1         # N, the smallest push found quickly (the CUSUM's design step)
false_alarms_per_hour: 0.01    # 1/h per sensor on noise alone (one per 100 h)
sensor_rate: 100.0             # Hz, the tactile publisher's rate
reapproach_distance: 0.00025   # m, a finger that lost contact closes at most this far past where it first touched
release_threshold: 0.05  # N, contact released below it (hysteresis, < noise_threshold; ~2 sigma of the noise)
contact_samples: 1       # consecutive new samples above f_theta for contact (paper: 1)
release_samples: 5       # consecutive new samples below release_threshold for release (50 ms at 100 Hz)
sensor_timeout: 0.1      # s, no accepted sample for this long (controller clock): the sensor is stale
max_stamp_skew: 0.05     # s, stamps beyond now + skew or before now - (max_sensor_latency + skew) are rejected
max_sensor_latency: 0.2  # s, oldest a sample may be on arrival (the sensors' latency, with a margin)

# Phase III.
delay_compensation: true # predict each force to the present (Smith predictor on Hooke's law; paper: false)
settle_criterion: window # window: mean and sd of the last settle_time of samples; each_cycle: every cycle (paper)
goal_tolerance: 0.1      # N, |f - f_goal| within it counts as reached; keep it >= 3 sigma of the sensor noise
settle_time: 0.3         # s, within tolerance this long: FINISH succeeds
settle_timeout: 15.0     # s, FINISH aborts if not settled this long after entering phase III (the
                         # paper's gains need about 6 s on the glass bottle)
jacobian_damping: 0.001  # m, damped least squares lambda
stiffness_estimation: false    # learn k online from force against squeeze (RLS; off by default until a sensor's bias jump cannot teach it: README)
stiffness_min: 100.0           # N/m, floor of the estimate (a low k is a high loop gain)
stiffness_max: 25000.0         # N/m, ceiling of the estimate
stiffness_memory: 0.3          # s, forgetting time constant of the estimate (short: a flattened object is a new line)
stiffness_min_excitation: 5.0e-5 # m, sd of the squeeze needed to learn (held still: k stays)
proportional_cutoff: .inf      # Hz, low-pass on what Kp sees (2 halves the jitter, but one sensor's jump then reaches the other fingers: README)
drift_compensation: none       # hold the object where grasped: none (paper; the default, see README), hold (in HOLD mode) or always
drift_kp: 0.5                  # 1, proportional gain on the contacts' centroid offset
drift_ki: 2.0                  # 1/s, integral gain
drift_max_offset: 0.01         # m, bound of the integral term per axis
drift_balance_rate: 1.0        # 1/s, how fast the held frame follows the forces' balance
drift_tolerance: 0.0           # m, how far it may follow (0: held exactly where it was taken)

# Safety envelope.
max_delta_q: 5.0e-5      # m per cycle (50 mm/s at 1 kHz), largest command step in phase III
backoff_speed: 0.01      # m/s, retreat speed while a force exceeds max_force
overload_stiffness_ratio: 5.0 # 1, no joint closes while the commands since a sample could, at this x k, have passed max_force (0: off)
rejoin_speed: 0.005      # m/s, a finger that lost contact closes again this slowly

# Force closure. The fingers oppose each other, so two contacts are force-closure; the
# geometric test confirms it from the URDF (all_sensors would be the cheap equivalent).
closure_predicate: geometric
contact_model: soft_finger
friction_coefficient: 0.3    # 1, conservative Coulomb mu
torsion_coefficient: 0.005   # m, mu_tau
friction_cone_edges: 8       # sides of the pyramid inscribed in each cone
