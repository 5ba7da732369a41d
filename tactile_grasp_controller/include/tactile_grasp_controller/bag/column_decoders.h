// Decoders of the message types the analysis reads as columns, straight from their ROS 1 bytes
// (ros::serialization::IStream) into per-kind columns: bag time, interned name lists, and the
// values per name as rows of varying length. Every length field is checked against the bytes
// left: a message shorter than its layout is a BagFormatError, never a read out of bounds.
// A decoder is used only for connections whose type and md5sum are the expected ones.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "tactile_grasp_controller/bag/bag_stream.h"

namespace tactile_grasp_controller::bag {

enum class Kind { kJointStates, kControllerState, kTactile, kGraspState };
constexpr Kind kKinds[] = {Kind::kJointStates, Kind::kControllerState, Kind::kTactile,
                           Kind::kGraspState};

// "joint_states", "controller_state", "tactile", "grasp_state".
const char* kindName(Kind kind);
std::optional<Kind> kindNamed(const std::string& name);
// The type a connection must have, as ROS 1 records it ("sensor_msgs/JointState").
const char* kindType(Kind kind);
// The md5sums of the standard definitions (JointState, JointTrajectoryControllerState); none
// for this package's own messages, whose digests the caller computes from msg/.
std::vector<std::string> builtinDigests(Kind kind);
// True when `type` names the same type as `expected` ("pkg/Name" or "pkg/msg/Name").
bool sameType(const std::string& type, const std::string& expected);

// Every distinct name list seen, interned: columns hold an index into lists().
class NameSets {
 public:
  // The last list a connection's field had, so that a repeated list costs one memcmp.
  struct Cache {
    std::string bytes;
    int32_t index = -1;
  };
  // The index of the string[] serialized at [data, data + size) (a well-formed one).
  int32_t intern(const uint8_t* data, std::size_t size, Cache& cache);
  const std::vector<std::vector<std::string>>& lists() const { return lists_; }

 private:
  std::unordered_map<std::string, int32_t> index_;
  std::vector<std::vector<std::string>> lists_;
};

// One row of values per message, rows of varying length.
template <typename T>
struct Rows {
  std::vector<T> values;
  std::vector<uint32_t> lengths;

  void add(const uint8_t* data, uint32_t count);
  // Row-major (rows x width) into `out`, each row padded with `pad`.
  void fill(T* out, std::size_t width, T pad) const;
  void clear() {
    values.clear();
    lengths.clear();
  }
};

struct JointStateColumns {
  std::vector<int64_t> t;
  std::vector<int32_t> names;
  Rows<double> position;
  std::size_t width = 0;
};

struct ControllerStateColumns {
  std::vector<int64_t> t;
  std::vector<int32_t> names;  // joint_names
  Rows<double> desired;        // desired.positions
  Rows<double> actual;         // actual.positions
  std::size_t width = 0;
};

struct TactileColumns {
  std::vector<int64_t> t;
  std::vector<int64_t> stamp;  // ns, header.stamp
  std::vector<int32_t> names;
  Rows<double> force;
  std::size_t width = 0;
};

struct GraspStateColumns {
  std::vector<int64_t> t;
  std::vector<int64_t> stamp;
  std::vector<int32_t> names;  // sensor_names
  std::vector<int32_t> joint_names;
  Rows<uint8_t> contact;  // 0 or 1
  Rows<double> force;
  Rows<double> goal;
  std::vector<uint8_t> force_closure;  // 0 or 1
  std::vector<uint8_t> outcome;
  std::size_t width = 0;
};

// The name caches of one connection.
struct ConnectionCaches {
  NameSets::Cache names;
  NameSets::Cache joint_names;
};

// Each appends one message (all or nothing) or throws BagFormatError naming the message.
void decodeJointState(const MessageView& message, NameSets& names, ConnectionCaches& caches,
                      JointStateColumns& out);
void decodeControllerState(const MessageView& message, NameSets& names, ConnectionCaches& caches,
                           ControllerStateColumns& out);
void decodeTactileForces(const MessageView& message, NameSets& names, ConnectionCaches& caches,
                         TactileColumns& out);
void decodeGraspState(const MessageView& message, NameSets& names, ConnectionCaches& caches,
                      GraspStateColumns& out);

}  // namespace tactile_grasp_controller::bag
