// Grasp parameters from the ROS parameter server: the controller's `grasp` namespace holds the
// same keys as config/tiago_gripper.yaml, so the core's YAML loader and validation serve both.
#pragma once

#include <xmlrpcpp/XmlRpcValue.h>

#include <string>

#include "tactile_grasp_controller/core/parameters.h"

namespace tactile_grasp_controller::ros_glue {

// XML-RPC values as YAML flow text (JSON is YAML): maps, lists, strings, numbers, booleans.
std::string toYaml(const XmlRpc::XmlRpcValue& value);

// Throws core::InvalidParameters / std::runtime_error with the core's messages.
core::GraspParameters parametersFromXmlRpc(const XmlRpc::XmlRpcValue& value);

}  // namespace tactile_grasp_controller::ros_glue
