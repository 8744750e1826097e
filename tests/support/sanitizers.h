#pragma once
// SEABED_UNDER_ASAN: 1 when this translation unit is built with
// AddressSanitizer, by GCC (which defines __SANITIZE_ADDRESS__) or by clang
// (which tells through __has_feature). Tests that wait on the server scale
// their time limits by it, and memory bounds allow for the sanitizer's
// quarantine.
#if defined(__SANITIZE_ADDRESS__)
#define SEABED_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SEABED_UNDER_ASAN 1
#endif
#endif
#ifndef SEABED_UNDER_ASAN
#define SEABED_UNDER_ASAN 0
#endif
