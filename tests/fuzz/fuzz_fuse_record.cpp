// The fuse input's JSON Lines record (docs/formats.md): the fast parser and the reference parser
// must agree, accept or refuse, on every line.
#include <cstdlib>

#include "fuzz_common.hpp"
#include "io/fuse_log.hpp"
#include "io/fuse_record_parser.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace contactfuse;
  static FuseRecordParser parser;
  FuseRecord fast, reference;
  const std::string_view line = fuzz::text(data, size);
  bool reference_ok = true;
  try {
    parse_fuse_record(line, reference);
  } catch (const Error&) {
    reference_ok = false;
  }
  if (parser.parse_fast(line, fast) && !reference_ok) std::abort();  // the fast path took a bad record
  fuzz::expect_answer([&] { parser.parse(line, fast); });
  return 0;
}
