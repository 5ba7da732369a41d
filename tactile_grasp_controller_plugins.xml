<library path="lib/libtactile_grasp_controller_plugin">
  <class name="tactile_grasp_controller/TactileGraspController"
         type="tactile_grasp_controller::TactileGraspController"
         base_class_type="controller_interface::ControllerBase">
    <description>
      A JointTrajectoryController (position interface) that stops each finger at the first touch
      and holds target normal forces once the grasp is force-closure.
    </description>
  </class>
</library>
