#pragma once
// Output files that are either whole or absent. Every file a command writes
// (metrics.json, timeseries.csv, junit.xml, report.html, sweep CSVs and
// summaries, the sweep manifest) goes through here:
//   write_file_durably  the text into PATH.tmp.<pid>, fsync, rename over PATH,
//                       fsync the folder; on any failure the temporary is
//                       removed and PATH is what it was before;
//   DurableWriter       the same for a file written in pieces (a long time
//                       series streamed through a small buffer): write()
//                       appends to the temporary, commit() syncs and renames;
//                       destroyed uncommitted, it removes the temporary;
//   DurableAppender     one line at a time onto an existing file, each line
//                       written whole and fsync'ed before the call returns,
//                       so a line reported done survives a crash or a full
//                       disk that stops the next one.
// Failures throw OutputError naming the path and the system's reason; the CLI
// prints it and exits 2.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace seabed {

class OutputError : public std::runtime_error {
 public:
  OutputError(const std::filesystem::path& path, const std::string& reason);
  const std::filesystem::path& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::filesystem::path path_;
  std::string reason_;
};

void write_file_durably(const std::filesystem::path& path, const std::string& text);

// Creates `path` with `text` only when no file of that name exists (atomic
// against a concurrent writer: the temporary is linked, not renamed, into
// place). Returns false, writing nothing, when the file was already there.
bool create_file_exclusively(const std::filesystem::path& path, const std::string& text);

class DurableWriter {
 public:
  explicit DurableWriter(const std::filesystem::path& path);  // creates PATH.tmp.<pid>
  ~DurableWriter();
  DurableWriter(const DurableWriter&) = delete;
  DurableWriter& operator=(const DurableWriter&) = delete;
  // Appends to the temporary; throws OutputError (the temporary removed) on failure.
  void write(std::string_view text);
  // fsync, rename over PATH, fsync the folder; throws OutputError on failure.
  void commit();

 private:
  void fail(int error);
  std::filesystem::path path_, temporary_;
  int fd_ = -1;
};

class DurableAppender {
 public:
  explicit DurableAppender(const std::filesystem::path& path);  // the file must exist
  ~DurableAppender();
  DurableAppender(const DurableAppender&) = delete;
  DurableAppender& operator=(const DurableAppender&) = delete;

  // Appends `line` (which carries its own newline) and syncs it to the disk.
  // After a failure the file is cut back to its length before the call, so it
  // never ends in part of a line.
  void append(const std::string& line);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace seabed
