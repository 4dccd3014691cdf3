#include "io/cfl_writer.hpp"

#include <ostream>
#include <stdexcept>

#include <xxhash.h>
#include <zstd.h>

#include "io/cfl_records.hpp"

namespace contactfuse::cfl {

Writer::Writer(std::ostream& out, Content content, WriterOptions options) : out_(out), options_(options) {
  if (options_.zstd_level < 0 || options_.zstd_level > 19)
    throw InputError("zstd level " + std::to_string(options_.zstd_level) + " is outside [0, 19]");
  std::string header(reinterpret_cast<const char*>(kMagic), sizeof kMagic);
  append(header, kVersionMajor);
  append(header, kVersionMinor);
  append(header, static_cast<std::uint32_t>(content));
  append(header, static_cast<std::uint32_t>(kFileHeaderBytes));
  append(header, std::uint32_t{0});
  append(header, static_cast<std::uint64_t>(XXH3_64bits(header.data(), header.size())));
  out_.write(header.data(), static_cast<std::streamsize>(header.size()));
}

Writer::~Writer() { ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_)); }

bool Writer::chunk(ChunkKind kind, std::string_view payload) {
  if (!out_) return false;
  Codec codec = Codec::kStored;
  std::string_view stored = payload;
  if (options_.zstd_level > 0 && payload.size() >= 64) {
    if (zstd_ == nullptr && (zstd_ = ZSTD_createCCtx()) == nullptr) throw std::bad_alloc();
    packed_.resize(ZSTD_compressBound(payload.size()));
    const std::size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), packed_.data(), packed_.size(),
                                            payload.data(), payload.size(), options_.zstd_level);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    if (n < payload.size()) codec = Codec::kZstd, stored = std::string_view(packed_.data(), n);
  }
  std::string head;
  append(head, static_cast<std::uint32_t>(kind));
  append(head, static_cast<std::uint32_t>(codec));
  append(head, static_cast<std::uint64_t>(stored.size()));
  append(head, static_cast<std::uint64_t>(payload.size()));
  append(head,
         static_cast<std::uint64_t>(XXH3_64bits_withSeed(stored.data(), stored.size(), XXH3_64bits(head.data(), 24))));
  static constexpr char kZeros[kAlignment] = {};
  out_.write(head.data(), static_cast<std::streamsize>(head.size()));
  out_.write(stored.data(), static_cast<std::streamsize>(stored.size()));
  out_.write(kZeros, static_cast<std::streamsize>(padded(stored.size()) - stored.size()));
  return static_cast<bool>(out_);
}

bool Writer::sources(const std::vector<std::string>& names) {
  encode_sources(names, payload_);
  return chunk(ChunkKind::kSources, payload_);
}

bool Writer::cloud(const HypothesisCloudView& cloud) {
  encode_cloud(cloud, payload_);
  return chunk(ChunkKind::kCloud, payload_);
}

bool Writer::detach(std::string_view source, double t_s) {
  encode_detach(source, t_s, payload_);
  return chunk(ChunkKind::kDetach, payload_);
}

}  // namespace contactfuse::cfl
