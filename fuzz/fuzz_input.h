#pragma once
// What the fuzz targets share: the input as text, and the files under the
// source tree they anchor relative paths to.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "description/user_file.h"

namespace seabed::fuzz {

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

inline std::filesystem::path source_path(const std::string& relative) {
  return std::filesystem::path(SEABED_SOURCE_ROOT) / relative;
}

// A shipped file's text; InputError (which aborts the fuzzer at start) when missing.
inline std::string source_text(const std::string& relative) {
  return read_user_text_file(source_path(relative));
}

}  // namespace seabed::fuzz
