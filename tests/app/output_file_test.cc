// The durable writers of app/output_file.h against the real file system:
// a failed write leaves the old file as it was and no temporary behind, a
// full device (/dev/full) is an OutputError naming the path, and an exclusive
// create never replaces what is there.
#include "app/output_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "support/test_folder.h"

namespace seabed {
namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class OutputFile : public testing::TestFolder {
 protected:
  OutputFile() : TestFolder("seabed_output_file_") {}
};

TEST_F(OutputFile, ReplacesTheFileWholeAndLeavesNoTemporary) {
  const fs::path file = dir_ / "a.csv";
  write_file_durably(file, "old\n");
  write_file_durably(file, "new\n");
  EXPECT_EQ(slurp(file), "new\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(OutputFile, APieceByPieceFileAppearsWholeAtItsCommitOnly) {
  const fs::path file = dir_ / "a.csv";
  write_file_durably(file, "old\n");
  {
    DurableWriter writer(file);
    writer.write("new ");
    writer.write("text\n");
    EXPECT_EQ(slurp(file), "old\n") << "not in place before the commit";
    writer.commit();
  }
  EXPECT_EQ(slurp(file), "new text\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
  {
    DurableWriter abandoned(file);
    abandoned.write("half");
  }  // destroyed uncommitted (an exception on the way): the temporary goes, the file stays
  EXPECT_EQ(slurp(file), "new text\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(OutputFile, AFolderThatCannotBeWrittenIsAnOutputErrorAndTheOldFileStays) {
  if (::geteuid() == 0) {
    // root writes into read-only folders; a missing folder fails for everyone.
    EXPECT_THROW(write_file_durably(dir_ / "missing" / "a.csv", "x"), OutputError);
    return;
  }
  const fs::path file = dir_ / "a.csv";
  write_file_durably(file, "old\n");
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_THROW(write_file_durably(file, "new\n"), OutputError);
  fs::permissions(dir_, fs::perms::owner_all);
  EXPECT_EQ(slurp(file), "old\n");
}

TEST_F(OutputFile, TheErrorNamesThePathAndTheReason) {
  try {
    write_file_durably(dir_ / "missing" / "metrics.json", "{}");
    FAIL() << "no error";
  } catch (const OutputError& error) {
    EXPECT_EQ(error.path(), dir_ / "missing" / "metrics.json");
    EXPECT_NE(std::string(error.what()).find("metrics.json"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("No such file"), std::string::npos) << error.what();
  }
}

TEST_F(OutputFile, AnExclusiveCreateNeverReplacesAnExistingFile) {
  const fs::path file = dir_ / "manifest.json";
  EXPECT_TRUE(create_file_exclusively(file, "first"));
  EXPECT_FALSE(create_file_exclusively(file, "second"));
  EXPECT_EQ(slurp(file), "first");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(OutputFile, AppendedLinesAreWholeAndAFullDeviceIsAnOutputError) {
  const fs::path file = dir_ / "rows.csv";
  write_file_durably(file, "run,x\n");
  {
    DurableAppender rows(file);
    rows.append("0,1\n");
    rows.append("1,2\n");
  }
  EXPECT_EQ(slurp(file), "run,x\n0,1\n1,2\n");
  DurableAppender full("/dev/full");  // every write fails with ENOSPC
  try {
    full.append("0,1\n");
    FAIL() << "no error";
  } catch (const OutputError& error) {
    EXPECT_NE(std::string(error.what()).find("No space left"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace seabed
