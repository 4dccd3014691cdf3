// A bag's structure and a message's lengths, checked before rosbag reads them (ros_bag_check.hpp).
// The layout is ROS's bag format 2.0: "#ROSBAG V2.0\n", then records of
//   u32 header_len, header (fields: u32 len, "name=value"), u32 data_len, data
// with op 0x03 the bag header (index_pos), 0x05 a chunk (compression, size: unpacked bytes; its data
// holds message records 0x02 and connection records 0x07), 0x04 the index of the chunk before it
// (count entries of u32 sec, u32 nsec, u32 offset into the unpacked chunk), 0x07 connections and
// 0x06 chunk infos (chunk_pos) after index_pos.
#include "ros/ros_bag_check.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <vector>

#include "contactfuse/core/errors.hpp"

namespace contactfuse::rosbag_io {
namespace {

std::uint32_t u32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;  // the format is little-endian, as is every machine contactfuse is built for
}

/// One record's header fields, by name.
using Fields = std::map<std::string, std::string>;

/// Parses header bytes [p, p + n) into fields; false when a field does not fit or has no '='.
bool parse_fields(const std::uint8_t* p, std::size_t n, Fields& out) {
  out.clear();
  std::size_t at = 0;
  while (at < n) {
    if (n - at < 4) return false;
    const std::uint32_t len = u32(p + at);
    at += 4;
    if (len > n - at) return false;
    const char* f = reinterpret_cast<const char*>(p + at);
    const char* eq = static_cast<const char*>(std::memchr(f, '=', len));
    if (!eq) return false;
    out[std::string(f, eq)] = std::string(eq + 1, f + len);
    at += len;
  }
  return true;
}

bool field_u32(const Fields& f, const char* name, std::uint32_t& v) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != 4) return false;
  v = u32(reinterpret_cast<const std::uint8_t*>(it->second.data()));
  return true;
}
bool field_u64(const Fields& f, const char* name, std::uint64_t& v) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != 8) return false;
  std::memcpy(&v, it->second.data(), 8);
  return true;
}
int op_of(const Fields& f) {
  const auto it = f.find("op");
  return it == f.end() || it->second.size() != 1 ? -1 : static_cast<std::uint8_t>(it->second[0]);
}

struct Failure {
  const std::string& path;
  [[noreturn]] void operator()(std::uint64_t at, const std::string& why) const {
    throw InputError(
        "ROS bag '" + path + "' cannot be read: it is damaged at byte " + std::to_string(at) + ": " + why +
        " (nothing of it is read: rosbag trusts these lengths; a bag cut short, such as a recording that was "
        "killed, has no index: `rosbag reindex` repairs it)");
  }
};

/// The start offsets of the message records (op 0x02) of an unpacked chunk, each inside it.
std::vector<std::uint32_t> message_records(const std::vector<std::uint8_t>& chunk, std::uint64_t chunk_at,
                                           const Failure& fail) {
  std::vector<std::uint32_t> starts;
  std::size_t at = 0;
  Fields f;
  while (at < chunk.size()) {
    const std::size_t left = chunk.size() - at;
    if (left < 8) fail(chunk_at, "the chunk's record at its byte " + std::to_string(at) + " is cut short");
    const std::uint32_t header_len = u32(chunk.data() + at);
    if (header_len > left - 8)
      fail(chunk_at, "the chunk's record at its byte " + std::to_string(at) + " has a header longer than the chunk");
    const std::uint32_t data_len = u32(chunk.data() + at + 4 + header_len);
    if (data_len > left - 8 - header_len)
      fail(chunk_at, "the chunk's record at its byte " + std::to_string(at) + " has data longer than the chunk");
    if (!parse_fields(chunk.data() + at + 4, header_len, f))
      fail(chunk_at, "the chunk's record at its byte " + std::to_string(at) + " has a malformed header");
    const int op = op_of(f);
    if (op == 0x02) starts.push_back(static_cast<std::uint32_t>(at));
    // A connection record's data is a header too (topic, type, md5sum, definition), and rosbag's parser
    // (ros::Header::parse) trusts each field's length: a field past the data is a read outside it.
    if (op == 0x07 && !parse_fields(chunk.data() + at + 8 + header_len, data_len, f))
      fail(chunk_at,
           "the chunk's connection record at its byte " + std::to_string(at) + " has malformed connection fields");
    at += 8 + std::size_t{header_len} + data_len;
  }
  return starts;
}

/// The unpacked chunk; nullopt when its lz4 or bz2 data does not unpack (rosbag then fails on each of
/// its messages, safely: it unpacks before it reads).
std::optional<std::vector<std::uint8_t>> unpack(const std::string& compression, std::vector<std::uint8_t>& packed,
                                                std::uint32_t size, std::uint64_t at, const Failure& fail) {
  if (size > kMaxChunkBytes) fail(at, "a chunk of " + std::to_string(size) + " bytes; at most 1 GiB is read");
  if (compression == "none") {
    if (packed.size() != size)
      fail(at,
           "an uncompressed chunk of " + std::to_string(packed.size()) + " bytes says it has " + std::to_string(size));
    return std::move(packed);
  }
  std::vector<std::uint8_t> out(size);
  unsigned int produced = size;
  if (compression == "lz4") {
    if (roslz4_buffToBuffDecompress(reinterpret_cast<char*>(packed.data()), static_cast<unsigned int>(packed.size()),
                                    reinterpret_cast<char*>(out.data()), &produced) < 0)
      return std::nullopt;
  } else if (compression == "bz2") {
    if (BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out.data()), &produced,
                                   reinterpret_cast<char*>(packed.data()), static_cast<unsigned int>(packed.size()), 0,
                                   0) != BZ_OK)
      return std::nullopt;  // rosbag fails on it too, before reading
    // rosbag's bz2 path does not compare the unpacked length with `size` and would read the rest of
    // its buffer at offsets nobody checked.
    if (produced != size)
      fail(at, "a bz2 chunk unpacks to " + std::to_string(produced) + " bytes but says " + std::to_string(size));
  } else {
    fail(at, "a chunk compressed with '" + compression + "' (rosbag writes none, lz4 and bz2)");
  }
  if (produced != size) return std::nullopt;
  return out;
}

/// The walk over a bag's top-level records: the file, what has been seen so far, and one check per
/// kind of record. Each check leaves the stream at the record's end.
class BagWalk {
 public:
  BagWalk(const std::string& path, std::ifstream& in, std::uint64_t file_size)
      : fail_{path}, in_(in), file_size_(file_size) {}

  void walk(BagStructure& report) {
    std::uint64_t at = 13;
    while (at < file_size_) at = record(at, report);
    if (index_pos_ == 0) fail_(13, "the bag header gives no index (the recording did not finish)");
    if (index_pos_ != file_size_ && !std::binary_search(record_starts_.begin(), record_starts_.end(), index_pos_))
      fail_(13, "the bag header's index_pos " + std::to_string(index_pos_) + " is not where a record starts");
    if (!chunk_starts_.empty() && index_pos_ <= chunk_starts_.back())
      fail_(13, "the bag header's index_pos is before its last chunk");
  }

 private:
  /// The record at `at`: its lengths and header checked, then its kind's check; the next record's start.
  std::uint64_t record(std::uint64_t at, BagStructure& report) {
    const std::uint64_t left = file_size_ - at;
    if (left < 8) fail_(at, "a record is cut short");
    std::uint8_t len[4];
    in_.read(reinterpret_cast<char*>(len), 4);
    const std::uint32_t header_len = u32(len);
    if (header_len > left - 8 || header_len > (1u << 24))
      fail_(at, "a record header of " + std::to_string(header_len) + " bytes");
    header_.resize(header_len);
    in_.read(reinterpret_cast<char*>(header_.data()), header_len);
    in_.read(reinterpret_cast<char*>(len), 4);
    if (!in_) fail_(at, "the file cannot be read here");
    const std::uint32_t data_len = u32(len);
    if (data_len > left - 8 - header_len)
      fail_(at, "a record's data of " + std::to_string(data_len) + " bytes runs past the end of the file");
    if (!parse_fields(header_.data(), header_len, f_)) fail_(at, "a malformed record header");
    const int op = op_of(f_);
    const std::uint64_t next = at + 8 + header_len + data_len;
    record_starts_.push_back(at);
    // rosbag reads the bag header at byte 13, and from its index_pos on only connections and chunk
    // infos: anything else there, or a bag header elsewhere, is a bag rosbag would read differently.
    if ((op == 0x03) != (at == 13))
      fail_(at, at == 13 ? "the first record is not the bag header" : "a second bag header");
    if (index_pos_ != 0 && at >= index_pos_ && op != 0x07 && op != 0x06)
      fail_(at,
            "a record of op " + std::to_string(op) + " in the index, where only connections and chunk infos belong");
    if (op == 0x05) {
      chunk(at, data_len, report);
    } else if (op == 0x04) {
      chunk_index(at, data_len);
    } else {
      other(at, op, data_len);
      in_.seekg(static_cast<std::streamoff>(next));
    }
    return next;
  }

  void read_data(std::uint64_t at, std::uint32_t data_len) {
    data_.resize(data_len);
    in_.read(reinterpret_cast<char*>(data_.data()), data_len);
    if (!in_) fail_(at, "the file cannot be read here");
  }

  /// A chunk: unpacked and walked (its message records' offsets kept for the index records after it).
  void chunk(std::uint64_t at, std::uint32_t data_len, BagStructure& report) {
    std::uint32_t size = 0;
    const auto compression = f_.find("compression");
    if (compression == f_.end() || !field_u32(f_, "size", size)) fail_(at, "a chunk without compression or size");
    if (data_len > kMaxChunkBytes)
      fail_(at, "a chunk of " + std::to_string(data_len) + " bytes; at most 1 GiB is read");
    read_data(at, data_len);
    const std::optional<std::vector<std::uint8_t>> unpacked = unpack(compression->second, data_, size, at, fail_);
    unreadable_ = !unpacked;
    if (unpacked)
      messages_ = message_records(*unpacked, at, fail_);
    else
      report.unpackable_chunks.push_back(at);
    chunk_starts_.push_back(at);
    in_chunk_index_ = true;
  }

  /// The index of the chunk just read: each entry at a message record of that chunk.
  void chunk_index(std::uint64_t at, std::uint32_t data_len) {
    std::uint32_t ver = 0, count = 0;
    if (!in_chunk_index_) fail_(at, "an index record that follows no chunk");
    if (!field_u32(f_, "ver", ver) || !field_u32(f_, "count", count) || ver != 1)
      fail_(at, "an index record without ver 1 or count");
    if (std::uint64_t{count} * 12 != data_len)
      fail_(at, "an index record of " + std::to_string(count) + " entries in " + std::to_string(data_len) + " bytes");
    read_data(at, data_len);
    for (std::uint32_t k = 0; k < count && !unreadable_; ++k) {
      const std::uint32_t offset = u32(data_.data() + 12 * k + 8);
      if (!std::binary_search(messages_.begin(), messages_.end(), offset))
        fail_(at, "index entry " + std::to_string(k) + " points at byte " + std::to_string(offset) +
                      " of its chunk, where no message record starts");
    }
  }

  /// The bag header, a chunk info, a connection or a message data record outside a chunk.
  void other(std::uint64_t at, int op, std::uint32_t data_len) {
    if (op == 0x03) {
      if (!field_u64(f_, "index_pos", index_pos_)) fail_(at, "a bag header without index_pos");
    } else if (op == 0x06) {
      std::uint64_t chunk_pos = 0;
      if (!field_u64(f_, "chunk_pos", chunk_pos) ||
          !std::binary_search(chunk_starts_.begin(), chunk_starts_.end(), chunk_pos))
        fail_(at, "a chunk info that points at no chunk");
    } else if (op == 0x07) {
      // See message_records: the connection fields are parsed by a reader that trusts their lengths.
      if (data_len > (1u << 24)) fail_(at, "a connection record of " + std::to_string(data_len) + " bytes");
      read_data(at, data_len);
      if (!parse_fields(data_.data(), data_len, f_)) fail_(at, "a connection record with malformed connection fields");
    } else if (op != 0x02) {
      fail_(at, "a record of unknown op " + std::to_string(op));
    }
    if (op != 0x07 && op != 0x02) in_chunk_index_ = false;
  }

  const Failure fail_;
  std::ifstream& in_;
  const std::uint64_t file_size_;
  std::uint64_t index_pos_ = 0;
  std::vector<std::uint8_t> header_, data_;
  Fields f_;
  std::vector<std::uint64_t> chunk_starts_, record_starts_;
  std::vector<std::uint32_t> messages_;  // of the last chunk, for the index records after it
  bool in_chunk_index_ = false, unreadable_ = false;
};

}  // namespace

BagStructure check_bag_structure(const std::string& path) {
  BagStructure report;
  const Failure fail{path};
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open ROS bag '" + path + "'");
  in.seekg(0, std::ios::end);
  const std::uint64_t file_size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  char magic[13] = {};
  in.read(magic, 13);
  if (!in || std::memcmp(magic, "#ROSBAG V", 9) != 0) fail(0, "it does not start with #ROSBAG V");
  if (std::memcmp(magic, "#ROSBAG V2.0\n", 13) != 0)
    throw InputError("ROS bag '" + path + "' is of format " + std::string(magic + 8, 4) +
                     "; contactfuse reads format 2.0 (`rosbag fix` migrates older bags)");
  BagWalk(path, in, file_size).walk(report);
  return report;
}

namespace {

/// Walks a serialized message, checking each length against the bytes left.
class Cursor {
 public:
  Cursor(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
  void skip(std::size_t bytes, const char* what) {
    if (bytes > n_ - at_) throw InputError(std::string("the message is cut short in ") + what);
    at_ += bytes;
  }
  std::uint32_t count(const char* what, std::size_t min_element_bytes) {
    if (4 > n_ - at_) throw InputError(std::string("the message is cut short in ") + what);
    const std::uint32_t v = u32(p_ + at_);
    at_ += 4;
    if (min_element_bytes && v > (n_ - at_) / min_element_bytes)
      throw InputError(std::string("the message claims ") + std::to_string(v) + " elements of " + what + " in " +
                       std::to_string(n_ - at_) + " bytes");
    return v;
  }
  void string(const char* what) { skip(count(what, 1), what); }
  void header() {
    skip(12, "header");
    string("header.frame_id");
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_, at_ = 0;
};

}  // namespace

void check_message_lengths(const std::uint8_t* bytes, std::size_t size, WireType type) {
  Cursor c(bytes, size);
  switch (type) {
    case WireType::kJointState: {
      c.header();
      const std::uint32_t names = c.count("name", 4);
      for (std::uint32_t i = 0; i < names; ++i) c.string("name");
      for (const char* field : {"position", "velocity", "effort"}) c.skip(8 * std::size_t{c.count(field, 8)}, field);
      return;
    }
    case WireType::kWrenchStamped: c.header(), c.skip(48, "wrench"); return;
    case WireType::kPoseStamped: c.header(), c.skip(56, "pose"); return;
    case WireType::kBool: c.skip(1, "data"); return;
    case WireType::kPointCloud2: {
      c.header();
      c.skip(8, "height, width");
      const std::uint32_t fields = c.count("fields", 13);
      for (std::uint32_t i = 0; i < fields; ++i) c.string("fields.name"), c.skip(9, "fields");
      c.skip(9, "is_bigendian, point_step, row_step");
      c.skip(c.count("data", 1), "data");
      c.skip(1, "is_dense");
      return;
    }
    case WireType::kFloat32MultiArray: {
      const std::uint32_t dims = c.count("layout.dim", 12);
      for (std::uint32_t i = 0; i < dims; ++i) c.string("layout.dim.label"), c.skip(8, "layout.dim");
      c.skip(4, "layout.data_offset");
      c.skip(4 * std::size_t{c.count("data", 4)}, "data");
      return;
    }
  }
}

}  // namespace contactfuse::rosbag_io
