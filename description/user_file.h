#pragma once
// Files named by a user: the scenario, the robot's URDF and drive data, meshes,
// the body-region table. Every check goes through open(2) and fstat(2) and
// turns what the system says into an InputError naming the path and the
// reason, so that something that exists is never reported as "not found":
//   "no such file", "is a directory", "is not a regular file (a FIFO)",
//   "is not a regular file (a character device)", "too many levels of symbolic
//   links", "file name too long", "permission denied", ...
// A file is read whole, but never more than kMaxUserFileBytes: an endless or
// huge input (a /proc file, a mistaken disk image) stops with an error instead
// of filling the memory.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace seabed {

inline constexpr std::size_t kMaxUserFileBytes = std::size_t{64} << 20;  // 64 MiB

// Why `path` cannot be read as a regular file ("" when it can). The reasons
// are the texts listed above; a missing file is "no such file".
std::string user_file_problem(const std::filesystem::path& path);

// True when the path names nothing at all (ENOENT or ENOTDIR), as opposed to
// something that exists but is unusable.
bool user_file_missing(const std::filesystem::path& path);

// The whole text of the regular file `path`. Throws InputError(path, "",
// PROBLEM): PROBLEM is the reason alone when `what` is empty, otherwise
// "cannot read the WHAT file: REASON".
// `max_bytes` raises the cap for files that are outputs read back (a sweep's
// CSV of a million runs is about 200 MiB).
std::string read_user_text_file(const std::filesystem::path& path, const std::string& what = "",
                                std::size_t max_bytes = kMaxUserFileBytes);

// A path named inside the user's file `referrer` (a scenario's robot and
// meshes, a sweep's scenario): an absolute one as it is, a relative one beside
// `referrer` first, then in the data folder (resource_root()); the first of
// the two that can be read wins. Returns it absolute and normalised. When
// neither can be, returns an empty path and sets *problem (else clears it):
//   WHAT not found: PATH                  (an absolute path)
//   WHAT PATH REASON                      (something there that cannot be read)
//   WHAT "NAME" not found: tried BESIDE (beside the REFERRER_KIND) and ROOT (the project root)
// for the caller's InputError. `name` must not be empty.
std::filesystem::path resolve_user_path(const std::filesystem::path& referrer, const std::string& name,
                                        const std::string& what, const std::string& referrer_kind,
                                        std::string* problem);

}  // namespace seabed
