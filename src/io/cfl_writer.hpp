// Writing a .cfl log (cfl_format.hpp) to a stream: the file header at construction, then one chunk
// a record. With a zstd level, each payload is compressed and kept compressed only when that makes
// it smaller, so a reader maps clouds in place whenever compression would not pay.
//
//   cfl::Writer log(out, cfl::Content::kClouds, {.zstd_level = 0});
//   log.sources({"tactile"}); log.cloud(view); log.detach("tactile", 0.3);   false once the stream failed
//
// Thread-safety: one writer, one thread at a time.
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "contactfuse/core/types.hpp"
#include "io/cfl_format.hpp"

namespace contactfuse::cfl {

struct WriterOptions {
  int zstd_level = 0;  ///< 0: every chunk stored; 1–19: zstd at that level where it saves bytes
};

class Writer {
 public:
  Writer(std::ostream& out, Content content, WriterOptions options = {});
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// One chunk with this payload. False when the stream has failed (now or before).
  bool chunk(ChunkKind kind, std::string_view payload);
  bool sources(const std::vector<std::string>& names);
  bool cloud(const HypothesisCloudView& cloud);
  bool detach(std::string_view source, double t_s);

 private:
  std::ostream& out_;
  WriterOptions options_;
  std::string payload_, packed_;
  void* zstd_ = nullptr;  // ZSTD_CCtx
};

}  // namespace contactfuse::cfl
