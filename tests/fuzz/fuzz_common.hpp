// What the fuzz targets share: the input as a file when the parser reads files (one per process, in
// the temporary folder), the shipped robot, and the rule that a contactfuse::Error is an answer, not
// a finding (anything else that escapes, a crash, a hang or a sanitizer report is one).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "contactfuse/core/errors.hpp"

namespace contactfuse::fuzz {

inline std::string_view text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Writes the input to this process's scratch file (with `extension`) and returns its path.
inline std::string as_file(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("contactfuse_fuzz_" + std::to_string(::getpid()) + extension))
          .string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs f; contactfuse's own errors are the documented answer to bad input.
template <class F>
void expect_answer(F&& f) {
  try {
    f();
  } catch (const Error&) {
  }
}

}  // namespace contactfuse::fuzz
