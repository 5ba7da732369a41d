# The grasp controller's state, published from the control loop (and written by the
# simulation with the same layout).
uint8 PHASE_TRAJECTORY=1
uint8 PHASE_CONTACT=2
uint8 PHASE_FORCE_CONTROL=3
uint8 OUTCOME_RUNNING=0
uint8 OUTCOME_SUCCEEDED=1
uint8 OUTCOME_NOT_SETTLED=2

Header header

# Per sensor, in the order of sensor_names.
string[] sensor_names
uint8[] sensor_phase
bool[] contact
bool[] stale            # no acceptable sample within sensor_timeout (controller clock)
float64[] force          # N, last valid sample
float64[] goal           # N, after clamping
float64[] error          # N, goal - force

# Per controlled joint, in the order of joint_names.
string[] joint_names
uint8[] joint_phase
float64[] command        # rad or m, what the controller commands
float64[] delta          # rad or m, J^+ u of eq. (5); 0 outside phase III

bool force_closure
float64 closure_margin
bool closure_pending     # always false: closure is solved in the control cycle (kept for the layout)
uint8 outcome
uint32 events            # GraspEvent bits of this cycle (see grasp_controller.h)

# Appended fields (older readers ignore them), per sensor in the order of sensor_names.
bool[] invalid            # the last accepted sample's force was NaN or infinite
uint32[] rejected_samples # samples rejected for their stamp (non-finite, future, backwards, old)
# Appended: of the grasp.
float64 stiffness         # N/m, the k of eq. (3) in use (learnt with stiffness_estimation)
