#pragma once
// printf into a std::string, for the tables and reports of the headless commands.

#include <string>

namespace seabed {

std::string printf_string(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace seabed
