# The fingertip sensors of a real TIAGo whose robot description is PAL's stock one, which has no
# fingertip sensor links: each sensor is given by the finger link it is fixed to (`parent`) and
# its pose there (`origin`, URDF convention: xyz in m, rpy in rad).
# launch/tiago_tactile_gripper.launch loads this file over config/tiago_gripper.yaml in
# gripper_controller/grasp, so it replaces only `sensors`; every other grasp parameter comes
# from config/tiago_gripper.yaml. (The fake gripper keeps config/tiago_gripper.yaml's `frame:`
# sensors, whose links are in urdf/tiago_tactile_gripper.urdf.)
#
# Where the numbers come from: pal_gripper_description, urdf/gripper.urdf.xacro
# (github.com/pal-robotics/pal_gripper, kinetic-devel, TIAGo's ROS 1 release), instantiated by
# tiago_description with name "gripper":
# - gripper_left_finger_joint and gripper_right_finger_joint are prismatic with their origin at
#   gripper_link (base_link in config/tiago_gripper.yaml); the left finger opens along -x of
#   gripper_link, the right one along +x, each from 0 (closed) to 0.045 m. The finger links
#   are not rotated, so their axes are gripper_link's.
# - Each finger's collision box is 0.01 x 0.05 x 0.11 m, centred at x = -0.005 (left) or
#   +0.005 (right), y = 0, z = -0.165 in its finger link: its inner face, the one that touches
#   the object, is the finger link's x = 0 plane, facing +x on the left finger and -x on the
#   right one, and it spans z = -0.11 to -0.22 (the finger mesh ends at z = -0.219).
#
# Estimates: the paper's load-cell fingers replace the stock ones and no description of them is
# published. The contact point is taken as the centre of the stock finger's contact face
# (x = 0, y = 0, z = -0.165); measure your fingertips and correct it, in particular z (where
# the fingertip pad sits along the finger) and x (the pad's thickness beyond the stock face,
# which moves the face towards the object by as much). For these parallel fingers the Jacobian
# is the joint axis wherever the point lies, and both sensors at the same height oppose each
# other, so an error in xyz moves the reported contact points but changes no command; the
# normal axes (+x left, -x right) and the parent links are what must be right.
sensors:
  - name: left                          # name in the tactile message
    parent: gripper_left_finger_link    # a link of TIAGo's robot_description
    origin: {xyz: [0.0, 0.0, -0.165], rpy: [0.0, 0.0, 0.0]}  # m, rad; estimate, see above
    normal_axis: [1, 0, 0]              # unit vector in the sensor frame, into the object
    goal_force: 1.0                     # N, target normal force in phase III
    max_force: 8.0                      # N, never exceeded: goals clamp, forces above back off
  - name: right
    parent: gripper_right_finger_link
    origin: {xyz: [0.0, 0.0, -0.165], rpy: [0.0, 0.0, 0.0]}
    normal_axis: [-1, 0, 0]
    goal_force: 1.0
    max_force: 8.0
