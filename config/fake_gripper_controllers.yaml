# The rest of the fake gripper's controllers (launch/fake_gripper.launch): joint states, and
# the stock JointTrajectoryController on the same joints, for comparison and switch_controller.
joint_state_controller:
  type: joint_state_controller/JointStateController
  publish_rate: 100                 # Hz

gripper_jtc:
  type: position_controllers/JointTrajectoryController
  joints: [gripper_left_finger_joint, gripper_right_finger_joint]
  constraints:
    goal_time: 0.5
    stopped_velocity_tolerance: 0.0
  state_publish_rate: 50
  action_monitor_rate: 50
