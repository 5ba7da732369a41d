#include "tactile_grasp_controller/bag/column_decoders.h"

#include <ros/serialization.h>

#include <algorithm>
#include <cstring>
#include <type_traits>

namespace tactile_grasp_controller::bag {
namespace {

struct Traits {
  Kind kind;
  const char* name;
  const char* type;
  const char* md5sum;  // of the standard definition; nullptr for this package's messages
};

constexpr Traits kTraits[] = {
    {Kind::kJointStates, "joint_states", "sensor_msgs/JointState",
     "3066dcd76a6cfaef579bd0f34173e9fd"},
    {Kind::kControllerState, "controller_state", "control_msgs/JointTrajectoryControllerState",
     "10817c60c2486ef6b33e97dcd87f4474"},
    {Kind::kTactile, "tactile", "tactile_grasp_controller/TactileForces", nullptr},
    {Kind::kGraspState, "grasp_state", "tactile_grasp_controller/GraspState", nullptr},
};

const Traits& traits(Kind kind) {
  for (const Traits& t : kTraits) {
    if (t.kind == kind) return t;
  }
  return kTraits[0];  // unreachable: every Kind is in the table
}

uint32_t loadU32(const uint8_t* p) {
  uint32_t value;
  std::memcpy(&value, p, sizeof(value));
  return value;
}

// Items of an array field (or the bytes of a string[] field) as they lie in the message.
struct Span {
  const uint8_t* data;
  uint32_t count;
  std::size_t bytes;
};

// Walks a message's fields in order with ros::serialization::IStream, checking every length
// against the bytes left before advancing over it (so that a corrupt length is an error, and
// never a pointer past the message).
class Cursor {
 public:
  Cursor(const MessageView& message, Kind kind)
      : stream_(const_cast<uint8_t*>(message.data), message.size), message_(message), kind_(kind) {}

  uint8_t u8() {
    need(1);
    uint8_t value;
    stream_ >> value;
    return value;
  }
  uint32_t u32() {
    need(4);
    uint32_t value;
    stream_ >> value;
    return value;
  }
  void skip(uint64_t bytes) {
    need(bytes);
    stream_.advance(static_cast<uint32_t>(bytes));
  }
  // std_msgs/Header: seq, stamp, frame_id. Returns the stamp in ns.
  int64_t header() {
    skip(4);
    const int64_t sec = u32();
    const int64_t nsec = u32();
    skip(u32());
    return sec * 1000000000 + nsec;
  }
  // An array of fixed-size items (uint32 count, then the items).
  Span array(std::size_t item) {
    const uint32_t count = u32();
    const uint64_t bytes = uint64_t{count} * item;
    need(bytes);
    const uint8_t* data = stream_.advance(static_cast<uint32_t>(bytes));
    return {data, count, static_cast<std::size_t>(bytes)};
  }
  // A string[]: its serialized bytes, count included (every string needs 4 bytes at least, so
  // a corrupt count ends at the message's end).
  Span strings() {
    const uint8_t* start = stream_.getData();
    const uint32_t count = u32();
    for (uint32_t i = 0; i < count; ++i) skip(u32());
    return {start, count, static_cast<std::size_t>(stream_.getData() - start)};
  }
  // trajectory_msgs/JointTrajectoryPoint: its positions; velocities, accelerations, effort and
  // time_from_start are stepped over.
  Span trajectoryPoint() {
    const Span positions = array(8);
    array(8);
    array(8);
    array(8);
    skip(8);
    return positions;
  }

 private:
  void need(uint64_t bytes) {
    if (bytes > stream_.getLength()) tooShort();
  }
  [[noreturn]] void tooShort() const {
    throw BagFormatError("message of connection " + std::to_string(message_.connection) +
                         " at byte " + std::to_string(message_.offset) + " in the chunk at byte " +
                         std::to_string(message_.chunk_pos) + ": shorter than its " +
                         traits(kind_).type + " layout");
  }

  ros::serialization::IStream stream_;
  const MessageView& message_;
  Kind kind_;
};

std::size_t widest(std::initializer_list<std::size_t> widths) { return std::max(widths); }

}  // namespace

const char* kindName(Kind kind) { return traits(kind).name; }

std::optional<Kind> kindNamed(const std::string& name) {
  for (const Traits& t : kTraits) {
    if (name == t.name) return t.kind;
  }
  return std::nullopt;
}

const char* kindType(Kind kind) { return traits(kind).type; }

std::vector<std::string> builtinDigests(Kind kind) {
  const char* md5sum = traits(kind).md5sum;
  if (md5sum == nullptr) return {};
  return {md5sum};
}

bool sameType(const std::string& type, const std::string& expected) {
  if (type == expected) return true;
  const auto at = type.find("/msg/");
  return at != std::string::npos && type.substr(0, at) + "/" + type.substr(at + 5) == expected;
}

int32_t NameSets::intern(const uint8_t* data, std::size_t size, Cache& cache) {
  if (cache.index >= 0 && cache.bytes.size() == size &&
      std::memcmp(cache.bytes.data(), data, size) == 0) {
    return cache.index;
  }
  cache.bytes.assign(reinterpret_cast<const char*>(data), size);
  const auto [it, inserted] = index_.emplace(cache.bytes, static_cast<int32_t>(lists_.size()));
  if (inserted) {
    // Well formed: the cursor walked it.
    std::vector<std::string> names(loadU32(data));
    std::size_t at = 4;
    for (std::string& name : names) {
      const uint32_t length = loadU32(data + at);
      name.assign(reinterpret_cast<const char*>(data + at + 4), length);
      at += 4 + std::size_t{length};
    }
    lists_.push_back(std::move(names));
  }
  cache.index = it->second;
  return cache.index;
}

template <typename T>
void Rows<T>::add(const uint8_t* data, uint32_t count) {
  const std::size_t at = values.size();
  lengths.push_back(count);
  if (count == 0) return;
  values.resize(at + count);
  std::memcpy(values.data() + at, data, std::size_t{count} * sizeof(T));
  if constexpr (std::is_same_v<T, uint8_t>) {  // bool[]: any non-zero byte is true
    for (std::size_t i = at; i < values.size(); ++i) values[i] = values[i] != 0;
  }
}

template <typename T>
void Rows<T>::fill(T* out, std::size_t width, T pad) const {
  const T* row = values.data();
  for (const uint32_t length : lengths) {
    const std::size_t n = std::min<std::size_t>(length, width);
    std::copy(row, row + n, out);
    std::fill(out + n, out + width, pad);
    row += length;
    out += width;
  }
}

template struct Rows<double>;
template struct Rows<uint8_t>;

void decodeJointState(const MessageView& message, NameSets& names, ConnectionCaches& caches,
                      JointStateColumns& out) {
  Cursor cursor(message, Kind::kJointStates);
  cursor.header();
  const Span name = cursor.strings();
  const Span position = cursor.array(8);
  cursor.array(8);  // velocity
  cursor.array(8);  // effort
  out.t.push_back(message.time);
  out.names.push_back(names.intern(name.data, name.bytes, caches.names));
  out.position.add(position.data, position.count);
  out.width = widest({out.width, name.count, position.count});
}

void decodeControllerState(const MessageView& message, NameSets& names, ConnectionCaches& caches,
                           ControllerStateColumns& out) {
  Cursor cursor(message, Kind::kControllerState);
  cursor.header();
  const Span joint_names = cursor.strings();
  const Span desired = cursor.trajectoryPoint();
  const Span actual = cursor.trajectoryPoint();
  cursor.trajectoryPoint();  // error
  out.t.push_back(message.time);
  out.names.push_back(names.intern(joint_names.data, joint_names.bytes, caches.names));
  out.desired.add(desired.data, desired.count);
  out.actual.add(actual.data, actual.count);
  out.width = widest({out.width, joint_names.count, desired.count, actual.count});
}

void decodeTactileForces(const MessageView& message, NameSets& names, ConnectionCaches& caches,
                         TactileColumns& out) {
  Cursor cursor(message, Kind::kTactile);
  const int64_t stamp = cursor.header();
  const Span sensor_names = cursor.strings();
  const Span forces = cursor.array(8);
  out.t.push_back(message.time);
  out.stamp.push_back(stamp);
  out.names.push_back(names.intern(sensor_names.data, sensor_names.bytes, caches.names));
  out.force.add(forces.data, forces.count);
  out.width = widest({out.width, sensor_names.count, forces.count});
}

void decodeGraspState(const MessageView& message, NameSets& names, ConnectionCaches& caches,
                      GraspStateColumns& out) {
  // msg/GraspState.msg, appended fields included.
  Cursor cursor(message, Kind::kGraspState);
  const int64_t stamp = cursor.header();
  const Span sensor_names = cursor.strings();
  cursor.array(1);  // sensor_phase
  const Span contact = cursor.array(1);
  cursor.array(1);  // stale
  const Span force = cursor.array(8);
  const Span goal = cursor.array(8);
  cursor.array(8);  // error
  const Span joint_names = cursor.strings();
  cursor.array(1);  // joint_phase
  cursor.array(8);  // command
  cursor.array(8);  // delta
  const uint8_t force_closure = cursor.u8();
  cursor.skip(8 + 1);  // closure_margin, closure_pending
  const uint8_t outcome = cursor.u8();
  cursor.skip(4);   // events
  cursor.array(1);  // invalid
  cursor.array(4);  // rejected_samples
  cursor.skip(8);   // stiffness
  out.t.push_back(message.time);
  out.stamp.push_back(stamp);
  out.names.push_back(names.intern(sensor_names.data, sensor_names.bytes, caches.names));
  out.joint_names.push_back(names.intern(joint_names.data, joint_names.bytes, caches.joint_names));
  out.contact.add(contact.data, contact.count);
  out.force.add(force.data, force.count);
  out.goal.add(goal.data, goal.count);
  out.force_closure.push_back(force_closure != 0);
  out.outcome.push_back(outcome);
  out.width = widest({out.width, sensor_names.count, contact.count, force.count, goal.count});
}

}  // namespace tactile_grasp_controller::bag
