# The tactile grasp controller for TIAGo's gripper, under the stock controller's name so that
# every client of /gripper_controller/follow_joint_trajectory keeps working: on the robot,
# launch/tiago_tactile_gripper.launch loads this and swaps it in for the running stock one. The
# tactile parameters go into gripper_controller/grasp from config/tiago_gripper.yaml.
# Units: s, Hz, m.
gripper_controller:
  type: tactile_grasp_controller/TactileGraspController
  joints: [gripper_left_finger_joint, gripper_right_finger_joint]
  constraints:                      # JTC's tolerances; checked for release (opening) goals only
    goal_time: 0.5                  # s
    stopped_velocity_tolerance: 0.0 # m/s, 0: not checked
  state_publish_rate: 50            # Hz, JTC's state topic
  action_monitor_rate: 50           # Hz, how often goal results are sent
  stop_trajectory_duration: 0.0     # s
  tactile_source: topic             # topic: TactileForces on tactile_topic; hardware: the
                                    # RobotHW's TactileSensorInterface, handles named as sensors
  tactile_topic: /tactile_forces    # TactileForces from the LabJack driver (or the fake gripper)
  grasp_state_publish_rate: 100     # Hz, ~grasp_state
  grasp_timeout: 2.0                # s after the trajectory's end without force closure: abort
