// A bag read as batches of columns: the connections of a few topics decoded into per-kind
// columns (column_decoders.h), those of other topics, or of a columnar topic with another type
// or definition, kept as raw bytes. Batches follow each other in time; memory is one chunk,
// the overlap of out-of-order chunks and one batch, whatever the bag's length.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "tactile_grasp_controller/bag/bag_stream.h"
#include "tactile_grasp_controller/bag/column_decoders.h"

namespace tactile_grasp_controller::bag {

struct ReaderOptions {
  std::map<Kind, std::string> columns;  // kind -> topic
  std::vector<std::string> raw;         // topics returned as bytes
  // Accepted md5sums per kind, besides builtinDigests(kind).
  std::map<Kind, std::vector<std::string>> digests;
  std::optional<int64_t> start;  // ns, bag time: [start, stop)
  std::optional<int64_t> stop;
  std::size_t batch_messages = 100000;
};

struct RawMessage {
  uint32_t connection = 0;
  int64_t time = 0;
  std::size_t at = 0;  // in ColumnBatch::raw_bytes
  uint32_t size = 0;
};

struct ColumnBatch {
  // ns: the batch holds exactly the messages in [the previous batch's end, end): every message
  // before `end` is in it or in an earlier batch, every later batch's are at `end` or after.
  // The last batch: its latest message's time + 1.
  int64_t end = 0;
  JointStateColumns joint_states;
  ControllerStateColumns controller_state;
  TactileColumns tactile;
  GraspStateColumns grasp_state;
  std::vector<RawMessage> raw;
  std::vector<uint8_t> raw_bytes;
  std::size_t messages = 0;
};

class ColumnReader {
 public:
  // Opens the bag (BagFormatError) and checks the options (std::invalid_argument: a topic
  // given twice, a batch of 0 messages).
  ColumnReader(const std::string& path, const ReaderOptions& options);

  const std::vector<Connection>& connections() const { return stream_.connections(); }
  const NameSets& nameSets() const { return names_; }
  std::optional<std::pair<int64_t, int64_t>> timeRange() const { return stream_.timeRange(); }

  // The next batch (batch_messages messages, more only to keep the messages of one time
  // together; in time order); false when the bag has no more. After a BagFormatError every call
  // throws it again.
  bool next(ColumnBatch& batch);

 private:
  struct Route {
    bool decoded = false;
    Kind kind = Kind::kJointStates;
    ConnectionCaches caches;
  };

  bool haveMessage();
  void add(const MessageView& message, ColumnBatch& batch);

  BagStream stream_;
  std::size_t batch_messages_;
  std::unordered_map<uint32_t, Route> routes_;
  NameSets names_;
  std::vector<MessageView> group_;
  std::size_t group_pos_ = 0;
  bool exhausted_ = false;
  int64_t last_time_ = 0;
  std::string failure_;
};

}  // namespace tactile_grasp_controller::bag
