// The messages of a few connections of a ROS 1 bag (format 2.0), chunk by chunk and in time
// order, without the bag's per-message index: only the connection records and one chunk-info
// record per chunk are held. Built on rosbag_storage's ChunkedFile (file access, bz2 and lz4)
// and ros::Header (record headers); rosbag::Bag is not used, since Bag::open loads an index
// entry for every message of the bag (some 64 bytes each).
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace rosbag {
class ChunkedFile;
}

namespace tactile_grasp_controller::bag {

// A bag that cannot be read; what() is one line naming what is wrong.
class BagFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A connection record of the bag's index.
struct Connection {
  uint32_t id = 0;
  std::string topic;
  std::string type;  // as recorded, "sensor_msgs/JointState"
  std::string md5sum;
  std::string message_definition;
};

// One message as it lies in the bag: valid until the next call of BagStream::next().
struct MessageView {
  uint32_t connection = 0;
  int64_t time = 0;  // ns, bag time
  const uint8_t* data = nullptr;
  uint32_t size = 0;
  uint64_t chunk_pos = 0;  // byte of the file where its chunk record starts (for errors)
  uint32_t offset = 0;     // byte of the chunk's uncompressed data where its record starts
};

// A chunk as the index describes it.
struct ChunkInfo {
  uint64_t pos = 0;                                   // of the chunk record
  int64_t start = 0;                                  // ns, earliest message
  int64_t end = 0;                                    // ns, latest message
  std::vector<std::pair<uint32_t, uint32_t>> counts;  // connection id, messages in the chunk
};

class BagStream {
 public:
  // Opens the bag and reads its file header, connection records and chunk infos; throws
  // BagFormatError for anything that is not a readable, indexed ROS 1 bag.
  explicit BagStream(const std::string& path);
  ~BagStream();
  BagStream(const BagStream&) = delete;
  BagStream& operator=(const BagStream&) = delete;

  const std::vector<Connection>& connections() const { return connections_; }

  // ns: the earliest and the latest message's time, from the chunk infos; none without chunks.
  std::optional<std::pair<int64_t, int64_t>> timeRange() const {
    if (chunks_.empty()) return std::nullopt;
    std::pair<int64_t, int64_t> range{chunks_.front().start, chunks_.front().end};
    for (const auto& chunk : chunks_) {
      range.first = std::min(range.first, chunk.start);
      range.second = std::max(range.second, chunk.end);
    }
    return range;
  }

  // The messages next() yields: those of `connections` with a time in [start, stop). Chunks
  // that hold none of them, or only messages outside the range, are never read. Before next().
  void select(const std::vector<uint32_t>& connections, std::optional<int64_t> start,
              std::optional<int64_t> stop);

  // The next messages in global time order (ties in file order), at least one; false when none
  // are left. They point into the decompressed chunk or the overlap buffer and stay valid until
  // the next call. Every message of a later call has a time >= the last one of this call.
  bool next(std::vector<MessageView>& messages);

 private:
  struct Pending {
    uint32_t connection;
    int64_t time;
    uint64_t chunk_pos;
    uint32_t offset;
    std::size_t at;  // in pending_bytes_
    uint32_t size;
  };

  void readFileHeader();
  void readIndex();
  void loadChunk(const ChunkInfo& chunk);
  void parseChunk(const ChunkInfo& chunk, std::vector<MessageView>& out);

  std::unique_ptr<rosbag::ChunkedFile> file_;
  uint64_t file_size_ = 0;
  uint64_t index_pos_ = 0;
  uint64_t data_start_ = 0;  // first byte after the file header record
  uint32_t conn_count_ = 0;
  uint32_t chunk_count_ = 0;
  std::vector<Connection> connections_;
  std::vector<ChunkInfo> chunks_;  // in file order

  // Selection.
  std::vector<uint32_t> wanted_;  // connection ids, sorted
  std::optional<int64_t> start_, stop_;
  std::vector<std::size_t> visit_;  // indices into chunks_, by start time then position
  std::size_t cursor_ = 0;

  // A buffer that grows without initialising its bytes (they are read or decompressed into
  // at once): a corrupt chunk size costs address space, not gigabytes of zeros.
  class Bytes {
   public:
    uint8_t* data() { return data_.get(); }
    std::size_t size() const { return size_; }
    void resize(std::size_t size);  // the contents are not kept when it grows

   private:
    std::unique_ptr<uint8_t[]> data_;
    std::size_t size_ = 0;
    std::size_t capacity_ = 0;
  };

  // One chunk at a time.
  Bytes compressed_;
  Bytes chunk_;
  std::vector<MessageView> fresh_;

  // The streaming merge: messages of chunks read already that are not yet due (time >= the next
  // chunk's start), in order, copied out of the chunk buffer. Two buffers, swapped, so that the
  // messages a call yields out of the overlap stay valid until the next call.
  std::vector<Pending> pending_;
  std::vector<uint8_t> pending_bytes_;
  std::vector<Pending> spare_;
  std::vector<uint8_t> spare_bytes_;
};

}  // namespace tactile_grasp_controller::bag
