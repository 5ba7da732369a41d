#include "tactile_grasp_controller/ros/parameter_loading.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace tactile_grasp_controller::ros_glue {
namespace {

void quote(std::ostringstream& out, const std::string& text) {
  out << '"';
  for (const char c : text) {
    if (c == '"' || c == '\\') out << '\\';
    out << c;
  }
  out << '"';
}

void emit(std::ostringstream& out, const XmlRpc::XmlRpcValue& v) {
  // XmlRpcValue's accessors are non-const; the copy is cheap for parameter trees.
  XmlRpc::XmlRpcValue value = v;
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      out << (static_cast<bool>(value) ? "true" : "false");
      break;
    case XmlRpc::XmlRpcValue::TypeInt:
      out << static_cast<int>(value);
      break;
    case XmlRpc::XmlRpcValue::TypeDouble: {
      // YAML's spellings of the non-finite numbers (rosparam loads `.inf` as +inf).
      const double number = static_cast<double>(value);
      if (std::isnan(number)) {
        out << ".nan";
      } else if (std::isinf(number)) {
        out << (number > 0 ? ".inf" : "-.inf");
      } else {
        out << std::setprecision(17) << number;
      }
      break;
    }
    case XmlRpc::XmlRpcValue::TypeString:
      quote(out, static_cast<std::string>(value));
      break;
    case XmlRpc::XmlRpcValue::TypeArray: {
      out << '[';
      for (int i = 0; i < value.size(); ++i) {
        if (i) out << ", ";
        emit(out, value[i]);
      }
      out << ']';
      break;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      out << '{';
      bool first = true;
      for (auto it = value.begin(); it != value.end(); ++it) {
        if (!first) out << ", ";
        first = false;
        quote(out, it->first);
        out << ": ";
        emit(out, it->second);
      }
      out << '}';
      break;
    }
    default:
      throw std::runtime_error("grasp parameters: unsupported XML-RPC value type");
  }
}

}  // namespace

std::string toYaml(const XmlRpc::XmlRpcValue& value) {
  std::ostringstream out;
  emit(out, value);
  return out.str();
}

core::GraspParameters parametersFromXmlRpc(const XmlRpc::XmlRpcValue& value) {
  return core::parametersFromYaml(toYaml(value));
}

}  // namespace tactile_grasp_controller::ros_glue
