#include "app/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace seabed {
namespace fs = std::filesystem;
namespace {

std::string reason_of(int error) { return std::strerror(error); }

// Writes all of `text` to `fd`; returns 0 or the errno of the failure.
int write_all(int fd, std::string_view text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

void sync_folder(const fs::path& file) {
  const fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // the rename is done; a folder we cannot open cannot be synced
  ::fsync(fd);
  ::close(fd);
}

// The text in a new temporary beside `path`, synced; returns its name.
fs::path write_temporary(const fs::path& path, const std::string& text) {
  const fs::path temporary = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(path, reason_of(errno));
  int error = write_all(fd, text);
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) {
    ::unlink(temporary.c_str());
    throw OutputError(path, reason_of(error));
  }
  return temporary;
}

}  // namespace

OutputError::OutputError(const fs::path& path, const std::string& reason)
    : std::runtime_error("cannot write " + path.string() + ": " + reason), path_(path), reason_(reason) {}

void write_file_durably(const fs::path& path, const std::string& text) {
  const fs::path temporary = write_temporary(path, text);
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw OutputError(path, reason_of(error));
  }
  sync_folder(path);
}

bool create_file_exclusively(const fs::path& path, const std::string& text) {
  const fs::path temporary = write_temporary(path, text);
  const int linked = ::link(temporary.c_str(), path.c_str());
  const int error = errno;
  ::unlink(temporary.c_str());
  if (linked == 0) {
    sync_folder(path);
    return true;
  }
  if (error == EEXIST) return false;
  throw OutputError(path, reason_of(error));
}

DurableWriter::DurableWriter(const fs::path& path)
    : path_(path), temporary_(path.string() + ".tmp." + std::to_string(::getpid())) {
  fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError(path_, reason_of(errno));
}

DurableWriter::~DurableWriter() {
  if (fd_ < 0) return;
  ::close(fd_);
  ::unlink(temporary_.c_str());
}

void DurableWriter::fail(int error) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(temporary_.c_str());
  throw OutputError(path_, reason_of(error));
}

void DurableWriter::write(std::string_view text) {
  if (fd_ < 0) throw OutputError(path_, "written after a failure or the commit");
  const int error = write_all(fd_, text);
  if (error != 0) fail(error);
}

void DurableWriter::commit() {
  if (fd_ < 0) throw OutputError(path_, "committed after a failure or twice");
  if (::fsync(fd_) != 0) fail(errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary_.c_str());
    throw OutputError(path_, reason_of(error));
  }
  if (::rename(temporary_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary_.c_str());
    throw OutputError(path_, reason_of(error));
  }
  sync_folder(path_);
}

DurableAppender::DurableAppender(const fs::path& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw OutputError(path, reason_of(errno));
}

DurableAppender::~DurableAppender() {
  if (fd_ >= 0) ::close(fd_);
}

void DurableAppender::append(const std::string& line) {
  struct stat before {};
  if (::fstat(fd_, &before) != 0) throw OutputError(path_, reason_of(errno));
  int error = write_all(fd_, line);
  if (error == 0 && ::fdatasync(fd_) != 0) error = errno;
  if (error != 0) {
    if (::ftruncate(fd_, before.st_size) == 0) ::fdatasync(fd_);
    throw OutputError(path_, reason_of(error));
  }
}

}  // namespace seabed
