#include "tactile_grasp_controller/bag/column_reader.h"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace tactile_grasp_controller::bag {

ColumnReader::ColumnReader(const std::string& path, const ReaderOptions& options)
    : stream_(path), batch_messages_(options.batch_messages) {
  if (batch_messages_ == 0) throw std::invalid_argument("batch_messages must be at least 1");
  std::map<std::string, Kind> kind_of;
  for (const auto& [kind, topic] : options.columns) {
    if (!kind_of.emplace(topic, kind).second) {
      throw std::invalid_argument("topic " + topic + " is given for two kinds (" +
                                  kindName(kind_of.at(topic)) + " and " + kindName(kind) + ")");
    }
  }
  const std::set<std::string> raw(options.raw.begin(), options.raw.end());
  for (const std::string& topic : raw) {
    if (kind_of.count(topic) != 0) {
      throw std::invalid_argument("topic " + topic + " is both in columns (" +
                                  kindName(kind_of.at(topic)) + ") and in raw");
    }
  }
  std::map<Kind, std::set<std::string>> accepted;
  for (const Kind kind : kKinds) {
    const auto digests = builtinDigests(kind);
    accepted[kind].insert(digests.begin(), digests.end());
    const auto extra = options.digests.find(kind);
    if (extra != options.digests.end()) {
      accepted[kind].insert(extra->second.begin(), extra->second.end());
    }
  }

  std::vector<uint32_t> wanted;
  for (const Connection& connection : stream_.connections()) {
    Route route;
    const auto kind = kind_of.find(connection.topic);
    if (kind != kind_of.end()) {
      route.kind = kind->second;
      route.decoded = sameType(connection.type, kindType(route.kind)) &&
                      accepted[route.kind].count(connection.md5sum) != 0;
    } else if (raw.count(connection.topic) == 0) {
      continue;
    }
    if (!routes_.emplace(connection.id, route).second) continue;  // a repeated record
    wanted.push_back(connection.id);
  }
  stream_.select(wanted, options.start, options.stop);
}

bool ColumnReader::haveMessage() {
  while (group_pos_ == group_.size()) {
    if (exhausted_) return false;
    group_pos_ = 0;
    if (!stream_.next(group_)) {
      group_.clear();
      exhausted_ = true;
    }
  }
  return true;
}

void ColumnReader::add(const MessageView& message, ColumnBatch& batch) {
  Route& route = routes_.at(message.connection);
  if (!route.decoded) {
    batch.raw.push_back({message.connection, message.time, batch.raw_bytes.size(), message.size});
    batch.raw_bytes.insert(batch.raw_bytes.end(), message.data, message.data + message.size);
  } else {
    switch (route.kind) {
      case Kind::kJointStates:
        decodeJointState(message, names_, route.caches, batch.joint_states);
        break;
      case Kind::kControllerState:
        decodeControllerState(message, names_, route.caches, batch.controller_state);
        break;
      case Kind::kTactile:
        decodeTactileForces(message, names_, route.caches, batch.tactile);
        break;
      case Kind::kGraspState:
        decodeGraspState(message, names_, route.caches, batch.grasp_state);
        break;
    }
  }
  ++batch.messages;
  last_time_ = message.time;
}

bool ColumnReader::next(ColumnBatch& batch) {
  batch = ColumnBatch{};
  if (!failure_.empty()) throw BagFormatError(failure_);
  try {
    if (!haveMessage()) return false;
    // A batch's messages are copied or decoded out of the chunk as they are added, so the
    // stream may move on to its next chunk (haveMessage) before the batch is handed out.
    // Messages of one time stay in one batch (past batch_messages if need be), so that a batch
    // is exactly the messages in [the previous batch's end, end).
    while (haveMessage() && (batch.messages < batch_messages_ ||
                             (batch.messages > 0 && group_[group_pos_].time == last_time_))) {
      add(group_[group_pos_++], batch);
    }
    batch.end = haveMessage() ? group_[group_pos_].time : last_time_ + 1;
  } catch (const BagFormatError& error) {
    failure_ = error.what();
    throw;
  }
  return true;
}

}  // namespace tactile_grasp_controller::bag
