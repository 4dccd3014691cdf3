#include "io/cfl_records.hpp"

#include <algorithm>
#include <limits>

#include "util/utf8.hpp"

namespace contactfuse::cfl {
namespace {

void append_name(std::string& out, std::string_view name) {
  if (name.size() > std::numeric_limits<std::uint32_t>::max()) throw InputError("a source name longer than 4 GiB");
  append(out, static_cast<std::uint32_t>(name.size()));
  out.append(name);
}

void append_column(std::string& out, std::span<const double> values) {
  out.append(reinterpret_cast<const char*>(values.data()), values.size_bytes());
}

/// Bounds-checked reading of a payload; every failure names what was being read.
class Cursor {
 public:
  explicit Cursor(std::span<const std::byte> bytes) : bytes_(bytes) {}
  const std::byte* take(std::uint64_t n, const char* what) {
    if (n > bytes_.size() - at_)
      throw InputError(std::string("the payload ends inside ") + what + " (" + std::to_string(bytes_.size()) +
                       " bytes)");
    const std::byte* p = bytes_.data() + at_;
    at_ += static_cast<std::size_t>(n);
    return p;
  }
  template <class T>
  T read(const char* what) {
    return load<T>(take(sizeof(T), what));
  }
  /// A source name: non-empty UTF-8, as the text logs require.
  std::string_view name(std::uint64_t n, const char* what) {
    const std::string_view s(reinterpret_cast<const char*>(take(n, what)), static_cast<std::size_t>(n));
    if (s.empty()) throw InputError(std::string(what) + " is empty");
    if (!valid_utf8(s)) throw InputError(std::string(what) + " is not valid UTF-8");
    return s;
  }
  std::size_t left() const { return bytes_.size() - at_; }
  std::span<const double> column(std::uint64_t n, const char* what) {
    if (n > (bytes_.size() - at_) / sizeof(double))
      throw InputError(std::string("the payload ends inside ") + what + " (" + std::to_string(bytes_.size()) +
                       " bytes)");
    return {reinterpret_cast<const double*>(take(n * sizeof(double), what)), static_cast<std::size_t>(n)};
  }
  void skip_padding(const char* what) {
    const std::size_t end = padded(at_);
    if (end > bytes_.size()) throw InputError(std::string("the payload ends inside ") + what);
    for (; at_ < end; ++at_)
      if (bytes_[at_] != std::byte{0}) throw InputError(std::string("non-zero bytes in ") + what);
  }
  void finish(const char* kind) const {
    if (at_ != bytes_.size())
      throw InputError(std::to_string(bytes_.size() - at_) + " bytes after the end of the " + kind +
                       " record in its chunk");
  }

 private:
  std::span<const std::byte> bytes_;
  std::size_t at_ = 0;
};

}  // namespace

void encode_sources(const std::vector<std::string>& names, std::string& payload) {
  payload.clear();
  append(payload, static_cast<std::uint32_t>(names.size()));
  for (const std::string& name : names) append_name(payload, name);
}

void encode_cloud(const HypothesisCloudView& c, std::string& payload) {
  payload.clear();
  const bool force = c.has_force();
  const CloudFixed fixed{c.t_s,
                         c.size(),
                         static_cast<std::uint8_t>(c.type),
                         static_cast<std::uint8_t>((c.replace ? kCloudReplace : 0) | (force ? kCloudHasForce : 0)),
                         0,
                         static_cast<std::uint32_t>(c.source.size())};
  if (c.source.size() > std::numeric_limits<std::uint32_t>::max()) throw InputError("a source name longer than 4 GiB");
  payload.reserve(sizeof fixed + padded(c.source.size()) + (force ? 7 : 4) * c.size() * sizeof(double));
  append(payload, fixed);
  payload.append(c.source);
  payload.resize(padded(payload.size()), '\0');
  append_column(payload, c.x_m), append_column(payload, c.y_m), append_column(payload, c.z_m);
  append_column(payload, c.likelihood);
  if (force) append_column(payload, c.fx_n), append_column(payload, c.fy_n), append_column(payload, c.fz_n);
}

void encode_detach(std::string_view source, double t_s, std::string& payload) {
  payload.clear();
  append(payload, t_s);
  append(payload, static_cast<std::uint32_t>(source.size()));
  append(payload, std::uint32_t{0});
  payload.append(source);
}

void decode_fuse_chunk(const Chunk& chunk, FuseRecordView& out) {
  Cursor in(chunk.payload);
  switch (chunk.kind) {
    case ChunkKind::kSources: {
      out.kind = FuseRecord::Kind::kHeader;
      out.sources.clear();
      const auto count = in.read<std::uint32_t>("the source count");
      if (count > in.left() / 5) throw InputError(std::to_string(count) + " sources in a shorter payload");
      for (std::uint32_t i = 0; i < count; ++i) {
        const auto n = in.read<std::uint32_t>("a source name's length");
        const std::string_view name = in.name(n, "a source name");
        if (std::find(out.sources.begin(), out.sources.end(), name) != out.sources.end())
          throw InputError("sources lists \"" + std::string(name) + "\" twice");
        out.sources.emplace_back(name);
      }
      in.finish("sources");
      return;
    }
    case ChunkKind::kCloud: {
      out.kind = FuseRecord::Kind::kCloud;
      const auto fixed = in.read<CloudFixed>("the cloud's fixed fields");
      HypothesisCloudView& c = out.cloud;
      c = HypothesisCloudView{};
      c.t_s = fixed.t_s;
      if (fixed.type > static_cast<std::uint8_t>(HypothesisType::kNull))
        throw InputError("cloud type " + std::to_string(fixed.type) + " is not 0 (regular), 1 (support) or 2 (null)");
      if ((fixed.flags & ~(kCloudReplace | kCloudHasForce)) != 0 || fixed.reserved != 0)
        throw InputError("unknown cloud flags " + std::to_string(fixed.flags) + " (or a non-zero reserved field)");
      c.type = static_cast<HypothesisType>(fixed.type);
      c.replace = (fixed.flags & kCloudReplace) != 0;
      c.source = in.name(fixed.source_bytes, "the source name");
      in.skip_padding("the source name's padding");
      const std::uint64_t n = fixed.points;
      c.x_m = in.column(n, "the x column"), c.y_m = in.column(n, "the y column"), c.z_m = in.column(n, "the z column");
      c.likelihood = in.column(n, "the likelihood column");
      if ((fixed.flags & kCloudHasForce) != 0 && n == 0)
        throw InputError("a cloud of no points flagged as carrying force");
      if ((fixed.flags & kCloudHasForce) != 0)
        c.fx_n = in.column(n, "the fx column"), c.fy_n = in.column(n, "the fy column"),
        c.fz_n = in.column(n, "the fz column");
      in.finish("cloud");
      return;
    }
    case ChunkKind::kDetach: {
      out.kind = FuseRecord::Kind::kDetach;
      out.cloud = HypothesisCloudView{};
      out.cloud.t_s = in.read<double>("the detach time");
      const auto n = in.read<std::uint32_t>("the source name's length");
      if (in.read<std::uint32_t>("the detach record's reserved field") != 0)
        throw InputError("a non-zero reserved field in a detach record");
      out.cloud.source = in.name(n, "the source name");
      in.finish("detach");
      return;
    }
    case ChunkKind::kSensorRecord: break;
  }
  throw InputError("chunk kind " + std::to_string(static_cast<std::uint32_t>(chunk.kind)) +
                   " is not a record of a hypothesis-cloud log (1 sources, 2 cloud, 3 detach)");
}

}  // namespace contactfuse::cfl
