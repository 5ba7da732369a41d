#include "tactile_grasp_controller/bag/bag_stream.h"

#include <lz4frame.h>
#include <ros/header.h>
#include <rosbag/chunked_file.h>
#include <rosbag/constants.h>
#include <rosbag/exceptions.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>

namespace tactile_grasp_controller::bag {
namespace {

constexpr char kVersionLine[] = "#ROSBAG V2.0\n";
constexpr uint64_t kVersionLength = sizeof(kVersionLine) - 1;  // 13
// Far above any record header a bag holds (a few fields of a few bytes); a length beyond it is
// corruption, not a header to allocate for.
constexpr uint32_t kMaxRecordHeader = 1u << 20;
// ros::Header::parse rejects longer fields itself (and logs); they are refused before it.
constexpr uint32_t kMaxField = 1000000;
const std::string kReindex = ": run `rosbag reindex` on it";

[[noreturn]] void fail(const std::string& what) { throw BagFormatError(what); }

std::string byteAt(uint64_t pos) { return "byte " + std::to_string(pos); }

uint32_t loadU32(const uint8_t* p) {
  uint32_t value;
  std::memcpy(&value, p, sizeof(value));
  return value;
}

// True when [data, data + size) is a sequence of fields (uint32 length, then "name=value"):
// the layout ros::Header::parse takes for granted, reading lengths without checking them.
bool wellFormed(const uint8_t* data, uint32_t size) {
  uint32_t at = 0;
  while (at < size) {
    if (size - at < 4) return false;
    const uint32_t length = loadU32(data + at);
    at += 4;
    if (length > size - at || length > kMaxField) return false;
    if (std::memchr(data + at, rosbag::FIELD_DELIM, length) == nullptr) return false;
    at += length;
  }
  return true;
}

// The fields of a record header or a connection header, checked, then parsed by ros::Header.
bool parseFields(ros::Header& header, const uint8_t* data, uint32_t size) {
  if (!wellFormed(data, size)) return false;
  header.getValues()->clear();
  std::string error;
  return header.parse(const_cast<uint8_t*>(data), size, error);
}

const ros::M_string& fieldsOf(ros::Header& header) { return *header.getValues(); }

// A field holding a little-endian number of exactly sizeof(T) bytes.
template <typename T>
bool number(const ros::M_string& fields, const std::string& name, T& out) {
  const auto it = fields.find(name);
  if (it == fields.end() || it->second.size() != sizeof(T)) return false;
  std::memcpy(&out, it->second.data(), sizeof(T));
  return true;
}

// A ROS time field (uint32 sec, uint32 nsec), in ns.
bool timeField(const ros::M_string& fields, const std::string& name, int64_t& out) {
  uint64_t packed;
  if (!number(fields, name, packed)) return false;
  out =
      static_cast<int64_t>(packed & 0xffffffffu) * 1000000000 + static_cast<int64_t>(packed >> 32);
  return true;
}

bool stringField(const ros::M_string& fields, const std::string& name, std::string& out) {
  const auto it = fields.find(name);
  if (it == fields.end()) return false;
  out = it->second;
  return true;
}

bool before(const MessageView& a, const MessageView& b) {
  if (a.time != b.time) return a.time < b.time;
  if (a.chunk_pos != b.chunk_pos) return a.chunk_pos < b.chunk_pos;
  return a.offset < b.offset;
}

void readBytes(rosbag::ChunkedFile& file, uint64_t pos, void* out, std::size_t size) {
  try {
    if (file.getOffset() != pos) file.seek(pos);
    file.read(out, size);
  } catch (const rosbag::BagException& error) {
    fail("read error at " + byteAt(pos) + ": " + error.what());
  }
}

// roslz4, rosbag's lz4, reads the frames ROS writes: independent blocks, a content checksum, no
// content size, no block checksums, no dictionary (FLG 0x64). Other writers' frames (rosbags:
// python-lz4's defaults, with the content size and without the checksum) are valid LZ4 that
// roslz4 refuses, and ROS 1's own tools with it; those are decompressed with liblz4's frame API.
bool roslz4Reads(const uint8_t* data, std::size_t size) {
  static const uint8_t kMagic[] = {0x04, 0x22, 0x4d, 0x18};
  if (size < 5 || std::memcmp(data, kMagic, 4) != 0) return true;  // roslz4 names the error
  const uint8_t flags = data[4];
  return flags == 0x64 || (flags >> 6) != 1;
}

// Decompresses one LZ4 frame into exactly `size` bytes; an error's name, or empty.
std::string decompressLz4Frame(uint8_t* out, std::size_t size, const uint8_t* in,
                               std::size_t in_size) {
  LZ4F_dctx* context = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&context, LZ4F_VERSION))) {
    return "no decompression context";
  }
  std::string error;
  std::size_t wrote = 0;
  std::size_t read = 0;
  std::size_t hint = 1;
  while (read < in_size && hint != 0) {
    std::size_t out_length = size - wrote;
    std::size_t in_length = in_size - read;
    hint = LZ4F_decompress(context, out + wrote, &out_length, in + read, &in_length, nullptr);
    if (LZ4F_isError(hint)) {
      error = LZ4F_getErrorName(hint);
      break;
    }
    wrote += out_length;
    read += in_length;
    if (hint != 0 && out_length == 0 && in_length == 0) {
      error = "more data than the chunk's size";
      break;
    }
  }
  LZ4F_freeDecompressionContext(context);
  if (error.empty() && hint != 0) error = "the frame is cut off";
  if (error.empty() && (wrote != size || read != in_size)) {
    error = std::to_string(wrote) + " bytes where the chunk's size is " + std::to_string(size);
  }
  return error;
}

enum class Record { kOk, kPastLimit, kCorrupt };

// Reads the record at `pos`: its header into `header` (checked, then parsed) and the position
// and length of its data, which must end by `limit`.
Record readRecord(rosbag::ChunkedFile& file, uint64_t pos, uint64_t limit,
                  std::vector<uint8_t>& scratch, ros::Header& header, uint64_t& data_pos,
                  uint32_t& data_length) {
  if (pos > limit || limit - pos < 4) return Record::kPastLimit;
  uint32_t header_length;
  readBytes(file, pos, &header_length, 4);
  if (header_length > kMaxRecordHeader) return Record::kCorrupt;
  if (limit - pos - 4 < uint64_t{header_length} + 4) return Record::kPastLimit;
  scratch.resize(header_length + 4);
  readBytes(file, pos + 4, scratch.data(), scratch.size());
  data_length = loadU32(scratch.data() + header_length);
  data_pos = pos + 8 + header_length;
  if (limit - data_pos < data_length) return Record::kPastLimit;
  if (!parseFields(header, scratch.data(), header_length)) return Record::kCorrupt;
  return Record::kOk;
}

}  // namespace

BagStream::BagStream(const std::string& path) : file_(std::make_unique<rosbag::ChunkedFile>()) {
  struct stat status {};
  if (::stat(path.c_str(), &status) != 0) {
    fail(errno == ENOENT ? "no such file" : std::string("cannot open: ") + std::strerror(errno));
  }
  if (S_ISDIR(status.st_mode)) {
    struct stat metadata {};
    if (::stat((path + "/metadata.yaml").c_str(), &metadata) == 0) {
      fail("a ROS 2 bag (sqlite3/mcap): not supported");
    }
    fail("a directory, not a bag file");
  }
  try {
    file_->openRead(path);
    file_->seek(0, SEEK_END);
    file_size_ = file_->getOffset();
    file_->seek(0);
  } catch (const rosbag::BagException&) {
    fail(std::string("cannot open: ") + std::strerror(errno));
  }
  readFileHeader();
  readIndex();
}

BagStream::~BagStream() = default;

void BagStream::Bytes::resize(std::size_t size) {
  if (size > capacity_) {
    const std::size_t capacity = size + size / 4;
    data_.reset(new uint8_t[capacity]);
    capacity_ = capacity;
  }
  size_ = size;
}

void BagStream::readFileHeader() {
  if (file_size_ == 0) fail("empty file (0 bytes): not a bag");
  char head[16] = {};
  const std::size_t head_size = static_cast<std::size_t>(std::min<uint64_t>(file_size_, 16));
  readBytes(*file_, 0, head, head_size);
  static const char kSqlite[] = "SQLite format 3";  // and a NUL: 16 bytes
  static const char kMcap[] = "\x89MCAP";
  if ((head_size == 16 && std::memcmp(head, kSqlite, 16) == 0) ||
      (head_size >= 5 && std::memcmp(head, kMcap, 5) == 0)) {
    fail("a ROS 2 bag (sqlite3/mcap): not supported");
  }
  if (head_size < kVersionLength || std::memcmp(head, kVersionLine, kVersionLength) != 0) {
    static const char kRosbag[] = "#ROSBAG V";
    if (head_size >= 12 && std::memcmp(head, kRosbag, 9) == 0) {
      fail("a ROS 1 bag of format V" + std::string(head + 9, 3) + ": only V2.0 is supported");
    }
    fail("not a ROS 1 bag (no '#ROSBAG V2.0' line)");
  }

  ros::Header header;
  std::vector<uint8_t> scratch;
  uint64_t data_pos = 0;
  uint32_t data_length = 0;
  switch (readRecord(*file_, kVersionLength, file_size_, scratch, header, data_pos, data_length)) {
    case Record::kPastLimit:
      fail("truncated: the file header runs past the end of the file (" +
           std::to_string(file_size_) + " bytes)");
    case Record::kCorrupt:
      fail("file header corrupt (its record header is not a list of fields)");
    case Record::kOk:
      break;
  }
  const auto& fields = fieldsOf(header);
  uint8_t op = 0;
  if (!number(fields, rosbag::OP_FIELD_NAME, op) || op != rosbag::OP_FILE_HEADER) {
    fail("file header corrupt (no file header record after the '#ROSBAG V2.0' line)");
  }
  std::string encryptor;
  if (stringField(fields, rosbag::ENCRYPTOR_FIELD_NAME, encryptor) && !encryptor.empty() &&
      encryptor != "rosbag/NoEncryptor") {
    fail("encrypted (" + encryptor + "): not supported");
  }
  if (!number(fields, rosbag::INDEX_POS_FIELD_NAME, index_pos_) ||
      !number(fields, rosbag::CONNECTION_COUNT_FIELD_NAME, conn_count_) ||
      !number(fields, rosbag::CHUNK_COUNT_FIELD_NAME, chunk_count_)) {
    fail("file header corrupt (index_pos, conn_count or chunk_count missing)");
  }
  data_start_ = data_pos + data_length;
  if (index_pos_ == 0) {
    fail("no index (index_pos 0: an unfinished recording)" + kReindex);
  }
  if (index_pos_ > file_size_) {
    fail("truncated: the index at " + byteAt(index_pos_) + " lies beyond the end of the file (" +
         std::to_string(file_size_) + " bytes)" + kReindex);
  }
  if (index_pos_ < data_start_) {
    fail("file header corrupt (index_pos " + std::to_string(index_pos_) +
         " lies inside the file header)");
  }
}

void BagStream::readIndex() {
  ros::Header header;
  ros::Header connection_header;
  std::vector<uint8_t> scratch;
  std::vector<uint8_t> data;
  uint64_t pos = index_pos_;
  while (pos < file_size_) {
    uint64_t data_pos = 0;
    uint32_t data_length = 0;
    switch (readRecord(*file_, pos, file_size_, scratch, header, data_pos, data_length)) {
      case Record::kPastLimit:
        fail("truncated: the index record at " + byteAt(pos) + " runs past the end of the file (" +
             std::to_string(file_size_) + " bytes)" + kReindex);
      case Record::kCorrupt:
        fail("index record at " + byteAt(pos) + ": record header corrupt" + kReindex);
      case Record::kOk:
        break;
    }
    const auto& fields = fieldsOf(header);
    uint8_t op = 0;
    if (!number(fields, rosbag::OP_FIELD_NAME, op)) {
      fail("index record at " + byteAt(pos) + ": record header corrupt (no op)" + kReindex);
    }
    if (op == rosbag::OP_CONNECTION) {
      Connection connection;
      data.resize(data_length);
      readBytes(*file_, data_pos, data.data(), data.size());
      if (!number(fields, rosbag::CONNECTION_FIELD_NAME, connection.id) ||
          !stringField(fields, rosbag::TOPIC_FIELD_NAME, connection.topic) ||
          !parseFields(connection_header, data.data(), data_length)) {
        fail("connection record at " + byteAt(pos) + ": corrupt" + kReindex);
      }
      const auto& values = fieldsOf(connection_header);
      if (!stringField(values, rosbag::TYPE_FIELD_NAME, connection.type) ||
          !stringField(values, "md5sum", connection.md5sum)) {
        fail("connection record at " + byteAt(pos) + ": no type or md5sum in its header" +
             kReindex);
      }
      stringField(values, "message_definition", connection.message_definition);
      connections_.push_back(std::move(connection));
    } else if (op == rosbag::OP_CHUNK_INFO) {
      ChunkInfo chunk;
      uint32_t version = 0;
      uint32_t count = 0;
      if (!number(fields, rosbag::VER_FIELD_NAME, version) ||
          !number(fields, rosbag::CHUNK_POS_FIELD_NAME, chunk.pos) ||
          !timeField(fields, rosbag::START_TIME_FIELD_NAME, chunk.start) ||
          !timeField(fields, rosbag::END_TIME_FIELD_NAME, chunk.end) ||
          !number(fields, rosbag::COUNT_FIELD_NAME, count)) {
        fail("chunk info at " + byteAt(pos) + ": record header corrupt" + kReindex);
      }
      if (version != rosbag::CHUNK_INFO_VERSION) {
        fail("chunk info at " + byteAt(pos) + ": version " + std::to_string(version) +
             ", only 1 is known");
      }
      if (uint64_t{count} * 8 != data_length) {
        fail("chunk info at " + byteAt(pos) + ": corrupt (" + std::to_string(count) +
             " connections in " + std::to_string(data_length) + " bytes)" + kReindex);
      }
      if (chunk.pos < data_start_ || chunk.pos >= index_pos_ || chunk.start > chunk.end) {
        fail("chunk info at " + byteAt(pos) + ": corrupt (a chunk at " + byteAt(chunk.pos) +
             ", outside the chunks' bytes " + std::to_string(data_start_) + " to " +
             std::to_string(index_pos_) + ", or ending before it starts)" + kReindex);
      }
      data.resize(data_length);
      readBytes(*file_, data_pos, data.data(), data.size());
      chunk.counts.resize(count);
      for (uint32_t i = 0; i < count; ++i) {
        chunk.counts[i] = {loadU32(data.data() + 8 * i), loadU32(data.data() + 8 * i + 4)};
      }
      chunks_.push_back(std::move(chunk));
    } else {
      fail("index record at " + byteAt(pos) + ": unexpected op " + std::to_string(op) + kReindex);
    }
    pos = data_pos + data_length;
  }
  if (connections_.size() != conn_count_ || chunks_.size() != chunk_count_) {
    fail("index at " + byteAt(index_pos_) + ": " + std::to_string(connections_.size()) +
         " connections and " + std::to_string(chunks_.size()) +
         " chunk infos where the file header announces " + std::to_string(conn_count_) + " and " +
         std::to_string(chunk_count_) + kReindex);
  }
}

void BagStream::select(const std::vector<uint32_t>& connections, std::optional<int64_t> start,
                       std::optional<int64_t> stop) {
  wanted_ = connections;
  std::sort(wanted_.begin(), wanted_.end());
  wanted_.erase(std::unique(wanted_.begin(), wanted_.end()), wanted_.end());
  start_ = start;
  stop_ = stop;
  visit_.clear();
  cursor_ = 0;
  pending_.clear();
  for (std::size_t i = 0; i < chunks_.size(); ++i) {
    const ChunkInfo& chunk = chunks_[i];
    if (start && chunk.end < *start) continue;
    if (stop && chunk.start >= *stop) continue;
    const bool wanted = std::any_of(chunk.counts.begin(), chunk.counts.end(), [&](const auto& c) {
      return c.second > 0 && std::binary_search(wanted_.begin(), wanted_.end(), c.first);
    });
    if (wanted) visit_.push_back(i);
  }
  std::stable_sort(visit_.begin(), visit_.end(), [&](std::size_t a, std::size_t b) {
    return chunks_[a].start < chunks_[b].start ||
           (chunks_[a].start == chunks_[b].start && chunks_[a].pos < chunks_[b].pos);
  });
}

void BagStream::loadChunk(const ChunkInfo& chunk) {
  const std::string where = "chunk at " + byteAt(chunk.pos);
  ros::Header header;
  std::vector<uint8_t> scratch;
  uint64_t data_pos = 0;
  uint32_t data_length = 0;
  switch (readRecord(*file_, chunk.pos, index_pos_, scratch, header, data_pos, data_length)) {
    case Record::kPastLimit:
      fail(where + ": record header corrupt (the record runs past the index at " +
           byteAt(index_pos_) + ")");
    case Record::kCorrupt:
      fail(where + ": record header corrupt");
    case Record::kOk:
      break;
  }
  const auto& fields = fieldsOf(header);
  uint8_t op = 0;
  std::string compression;
  uint32_t size = 0;
  if (!number(fields, rosbag::OP_FIELD_NAME, op) || op != rosbag::OP_CHUNK) {
    fail(where + ": record header corrupt (not a chunk record)" + kReindex);
  }
  if (!stringField(fields, rosbag::COMPRESSION_FIELD_NAME, compression) ||
      !number(fields, rosbag::SIZE_FIELD_NAME, size)) {
    fail(where + ": record header corrupt (no compression or size)");
  }
  if (compression == rosbag::COMPRESSION_NONE) {
    if (size != data_length) {
      fail(where + ": record header corrupt (size " + std::to_string(size) + " of " +
           std::to_string(data_length) + " bytes of uncompressed data)");
    }
    chunk_.resize(size);
    readBytes(*file_, data_pos, chunk_.data(), size);
    return;
  }
  rosbag::CompressionType type;
  if (compression == rosbag::COMPRESSION_BZ2) {
    type = rosbag::compression::BZ2;
  } else if (compression == rosbag::COMPRESSION_LZ4) {
    type = rosbag::compression::LZ4;
  } else {
    std::string shown;
    for (const char c : compression) shown += (c >= 32 && c < 127) ? c : '?';
    fail(where + ": unknown compression '" + shown + "'");
  }
  compressed_.resize(data_length);
  readBytes(*file_, data_pos, compressed_.data(), data_length);
  try {
    chunk_.resize(size);
  } catch (const std::bad_alloc&) {
    fail(where + ": record header corrupt (an uncompressed size of " + std::to_string(size) +
         " bytes, more than can be allocated)");
  }
  if (size == 0) return;
  if (type == rosbag::compression::LZ4 && !roslz4Reads(compressed_.data(), data_length)) {
    const std::string error =
        decompressLz4Frame(chunk_.data(), size, compressed_.data(), data_length);
    if (!error.empty()) fail(where + ": corrupt (lz4 error: " + error + ")");
    return;
  }
  try {
    file_->decompress(type, chunk_.data(), size, compressed_.data(), data_length);
  } catch (const rosbag::BagException& error) {
    fail(where + ": corrupt (" + compression + " error: " + error.what() + ")");
  }
}

void BagStream::parseChunk(const ChunkInfo& chunk, std::vector<MessageView>& out) {
  const uint8_t* data = chunk_.data();
  const auto size = static_cast<uint32_t>(chunk_.size());
  ros::Header header;
  auto corrupt = [&](uint32_t at, const std::string& why) {
    fail("chunk at " + byteAt(chunk.pos) + ": record header corrupt (the record at byte " +
         std::to_string(at) + " of its " + std::to_string(size) + " bytes: " + why + ")");
  };
  uint32_t at = 0;
  while (at < size) {
    if (size - at < 4) corrupt(at, "cut off");
    const uint32_t header_length = loadU32(data + at);
    if (header_length > size - at - 4 || size - at - 4 - header_length < 4) {
      corrupt(at, "its header runs past the chunk's end");
    }
    if (!parseFields(header, data + at + 4, header_length)) corrupt(at, "not a list of fields");
    const uint32_t data_at = at + 4 + header_length + 4;
    const uint32_t data_length = loadU32(data + data_at - 4);
    if (data_length > size - data_at) corrupt(at, "its data runs past the chunk's end");
    const auto& fields = fieldsOf(header);
    uint8_t op = 0;
    if (!number(fields, rosbag::OP_FIELD_NAME, op)) corrupt(at, "no op");
    if (op == rosbag::OP_MSG_DATA) {
      uint32_t connection = 0;
      int64_t time = 0;
      if (!number(fields, rosbag::CONNECTION_FIELD_NAME, connection) ||
          !timeField(fields, rosbag::TIME_FIELD_NAME, time)) {
        corrupt(at, "a message without conn or time");
      }
      if (time < chunk.start || time > chunk.end) {
        fail("chunk at " + byteAt(chunk.pos) + ": a message at " + std::to_string(time) +
             " ns lies outside the chunk's time range in the index (" +
             std::to_string(chunk.start) + " to " + std::to_string(chunk.end) + " ns)" + kReindex);
      }
      if ((!start_ || time >= *start_) && (!stop_ || time < *stop_) &&
          std::binary_search(wanted_.begin(), wanted_.end(), connection)) {
        out.push_back({connection, time, data + data_at, data_length, chunk.pos, at});
      }
    } else if (op != rosbag::OP_CONNECTION) {
      corrupt(at, "op " + std::to_string(op) + ", neither a message nor a connection");
    }
    at = data_at + data_length;
  }
}

bool BagStream::next(std::vector<MessageView>& out) {
  const auto by_time = [](const MessageView& a, const MessageView& b) { return a.time < b.time; };
  out.clear();
  while (cursor_ < visit_.size()) {
    const ChunkInfo& chunk = chunks_[visit_[cursor_++]];
    loadChunk(chunk);
    fresh_.clear();
    parseChunk(chunk, fresh_);
    if (!std::is_sorted(fresh_.begin(), fresh_.end(), by_time)) {
      std::stable_sort(fresh_.begin(), fresh_.end(), by_time);
    }
    // Due: what no later chunk can precede (every later chunk starts at `due` or after).
    const bool last = cursor_ == visit_.size();
    const int64_t due = last ? std::numeric_limits<int64_t>::max() : chunks_[visit_[cursor_]].start;
    if (pending_.empty()) {
      out.assign(fresh_.begin(), fresh_.end());
    } else {
      std::vector<MessageView> overlap;
      overlap.reserve(pending_.size());
      for (const Pending& p : pending_) {
        overlap.push_back(
            {p.connection, p.time, pending_bytes_.data() + p.at, p.size, p.chunk_pos, p.offset});
      }
      out.reserve(overlap.size() + fresh_.size());
      std::merge(overlap.begin(), overlap.end(), fresh_.begin(), fresh_.end(),
                 std::back_inserter(out), before);
    }
    const auto split = std::partition_point(
        out.begin(), out.end(), [&](const MessageView& m) { return last || m.time < due; });
    // What is not due yet moves to the other overlap buffer; the one the messages of this call
    // may point into stays as it is until the next call.
    spare_.clear();
    spare_bytes_.clear();
    for (auto m = split; m != out.end(); ++m) {
      spare_.push_back(
          {m->connection, m->time, m->chunk_pos, m->offset, spare_bytes_.size(), m->size});
      spare_bytes_.insert(spare_bytes_.end(), m->data, m->data + m->size);
    }
    pending_.swap(spare_);
    pending_bytes_.swap(spare_bytes_);
    out.erase(split, out.end());
    if (!out.empty()) return true;
  }
  return false;
}

}  // namespace tactile_grasp_controller::bag
