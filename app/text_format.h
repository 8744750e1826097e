#pragma once
// printf into a std::string, for the tables and reports of the headless
// commands; and the reading of the whole numbers in paths, CSV rows and options.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace seabed {

std::string printf_string(const char* format, ...) __attribute__((format(printf, 1, 2)));

// `text` as a whole number when it is decimal digits only (no sign, no space)
// and at most `max`; nullopt otherwise (also for a number too large for 64 bits).
std::optional<std::uint64_t> parse_unsigned(std::string_view text, std::uint64_t max);

}  // namespace seabed
