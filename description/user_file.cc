#include "description/user_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "description/check.h"
#include "description/input_error.h"
#include "description/resources.h"

namespace seabed {
namespace fs = std::filesystem;
namespace {

std::string reason_of_errno(int error) {
  switch (error) {
    case ENOENT: return "no such file";
    case ENOTDIR: return "no such file (a part of the path is not a folder)";
    case ELOOP: return "too many levels of symbolic links";
    case ENAMETOOLONG: return "file name too long";
    case EACCES: return "permission denied";
    case EISDIR: return "is a directory";
    default: return std::strerror(error);
  }
}

std::string reason_of_type(mode_t mode) {
  if (S_ISREG(mode)) return "";
  if (S_ISDIR(mode)) return "is a directory";
  if (S_ISFIFO(mode)) return "is not a regular file (a FIFO)";
  if (S_ISCHR(mode)) return "is not a regular file (a character device)";
  if (S_ISBLK(mode)) return "is not a regular file (a block device)";
  if (S_ISSOCK(mode)) return "is not a regular file (a socket)";
  return "is not a regular file";
}

std::string too_large(std::size_t max_bytes) {
  return "is larger than " + std::to_string(max_bytes >> 20) + " MiB, the limit for an input file";
}

// An open descriptor of the regular file `path`, or -1 with `reason` set.
// O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused below).
int open_regular(const std::filesystem::path& path, std::string* reason, std::size_t max_bytes = kMaxUserFileBytes) {
  if (path.empty()) {
    *reason = "no such file (an empty path)";
    return -1;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) {
    *reason = reason_of_errno(errno);
    return -1;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    *reason = reason_of_errno(errno);
    ::close(fd);
    return -1;
  }
  *reason = reason_of_type(st.st_mode);
  if (reason->empty() && static_cast<std::uintmax_t>(st.st_size) > max_bytes) *reason = too_large(max_bytes);
  if (!reason->empty()) {
    ::close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

std::string user_file_problem(const std::filesystem::path& path) {
  std::string reason;
  const int fd = open_regular(path, &reason);
  if (fd >= 0) ::close(fd);
  return reason;
}

bool user_file_missing(const std::filesystem::path& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) != 0 && (errno == ENOENT || errno == ENOTDIR);
}

std::string read_user_text_file(const std::filesystem::path& path, const std::string& what, std::size_t max_bytes) {
  const auto fail = [&](const std::string& reason) {
    throw InputError(path.string(), "", what.empty() ? reason : "cannot read the " + what + " file: " + reason);
  };
  std::string reason;
  const int fd = open_regular(path, &reason, max_bytes);
  if (fd < 0) fail(reason);
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      fail(reason_of_errno(error));
    }
    if (n == 0) break;
    // A file that grows past the limit while it is read (or that reports
    // size 0 and never ends, as /proc files do).
    if (text.size() + static_cast<std::size_t>(n) > max_bytes) {
      ::close(fd);
      fail(too_large(max_bytes));
    }
    text.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

fs::path resolve_user_path(const fs::path& referrer, const std::string& name, const std::string& what,
                           const std::string& referrer_kind, std::string* problem) {
  SEABED_CHECK(problem != nullptr && !name.empty());
  problem->clear();
  const fs::path given(name);
  const auto normal = [](const fs::path& p) {
    std::error_code error;
    const fs::path absolute = fs::absolute(p, error);
    return (error ? p : absolute).lexically_normal();
  };
  const auto unusable = [&](const fs::path& p) {
    *problem = what + " " + p.string() + " " + user_file_problem(p);
    return fs::path();
  };
  if (given.is_absolute()) {
    if (user_file_missing(given)) {
      *problem = what + " not found: " + given.string();
      return {};
    }
    if (!user_file_problem(given).empty()) return unusable(given);
    return given.lexically_normal();
  }
  const fs::path folder = referrer.parent_path();
  const fs::path beside = normal((folder.empty() ? fs::path(".") : folder) / given);
  const fs::path in_root = normal(resource_root() / given);
  if (user_file_problem(beside).empty()) return beside;
  if (user_file_problem(in_root).empty()) return in_root;
  if (!user_file_missing(beside)) return unusable(beside);
  if (!user_file_missing(in_root)) return unusable(in_root);
  *problem = what + " \"" + name + "\" not found: tried " + beside.string() + " (beside " + referrer_kind + ") and " +
             in_root.string() + " (the project root)";
  return {};
}

}  // namespace seabed
