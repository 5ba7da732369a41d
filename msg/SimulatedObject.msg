# Ground truth of the simulated object (simulation only; a robot has no such topic).
Header header
float64 position             # m, centre along the gripper's closing axis, + towards the left finger
float64 rest_diameter        # m, the diameter it would have if released now
float64 external_force       # N, applied by the simulated disturbance along +y
float64[] contact_forces     # N, true normal force at each fingertip (left, right)
float64 gap                  # m, between the fingertips' sensing surfaces: the held diameter
