#pragma once
// Which sanitizer this translation unit is built with, by GCC (which defines
// __SANITIZE_ADDRESS__ and __SANITIZE_THREAD__) or by clang (which tells
// through __has_feature).
// SEABED_UNDER_ASAN: AddressSanitizer. Tests that wait on the server scale
// their time limits by it, and memory bounds allow for its quarantine.
// SEABED_UNDER_MALLOC_SANITIZER: a sanitizer that interposes malloc itself
// (address, thread, memory), so that the allocation counter cannot.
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

#if SEABED_UNDER_ASAN || defined(__SANITIZE_THREAD__)
#define SEABED_UNDER_MALLOC_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define SEABED_UNDER_MALLOC_SANITIZER 1
#endif
#endif
#ifndef SEABED_UNDER_MALLOC_SANITIZER
#define SEABED_UNDER_MALLOC_SANITIZER 0
#endif
