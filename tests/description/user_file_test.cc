// The reader of the user's files (description/user_file.cc): what is wrong
// with a path named as what it is, the size cap, and where a relative path
// named inside a file is looked for (resolve_user_path).

#include "description/user_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <string>

#include "description/input_error.h"
#include "description/resources.h"
#include "support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;

class UserFile : public testing::TestFolder {
 protected:
  UserFile() : TestFolder("seabed_user_file_") {}
  fs::path write(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  std::string read_error(const fs::path& path, const std::string& what = "",
                         std::size_t max_bytes = kMaxUserFileBytes) {
    try {
      read_user_text_file(path, what, max_bytes);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(UserFile, NamesWhatIsWrongWithAPath) {
  write(dir_ / "ok.json", "{}");
  fs::create_directories(dir_ / "folder.json");
  ASSERT_EQ(::mkfifo((dir_ / "fifo.json").c_str(), 0644), 0);
  EXPECT_EQ(user_file_problem(dir_ / "ok.json"), "");
  EXPECT_EQ(user_file_problem(dir_ / "none.json"), "no such file");
  EXPECT_EQ(user_file_problem(dir_ / "folder.json"), "is a directory");
  EXPECT_EQ(user_file_problem(dir_ / "fifo.json"), "is not a regular file (a FIFO)");
  EXPECT_EQ(user_file_problem(dir_ / std::string(5000, 'x')), "file name too long");
  EXPECT_EQ(user_file_problem(""), "no such file (an empty path)");
  EXPECT_TRUE(user_file_missing(dir_ / "none.json"));
  EXPECT_TRUE(user_file_missing(dir_ / "ok.json/below"));  // ENOTDIR
  EXPECT_FALSE(user_file_missing(dir_ / "folder.json"));
  EXPECT_FALSE(user_file_missing(dir_ / "fifo.json"));
}

TEST_F(UserFile, ReadsAWholeFileAndRefusesOneOverItsCap) {
  const std::string text = "line 1\nline 2\n";
  EXPECT_EQ(read_user_text_file(write(dir_ / "a.txt", text)), text);
  const fs::path big = write(dir_ / "big.txt", std::string((std::size_t{1} << 20) + 1, 'x'));
  EXPECT_EQ(read_error(big, "", std::size_t{1} << 20), big.string() + ": is larger than 1 MiB, the limit for an input file");
  EXPECT_EQ(read_user_text_file(big, "", std::size_t{2} << 20).size(), (std::size_t{1} << 20) + 1);
  EXPECT_EQ(read_error(dir_ / "none.txt", "drive data"),
            (dir_ / "none.txt").string() + ": cannot read the drive data file: no such file");
}

TEST_F(UserFile, ADeviceIsRefusedBeforeAnyRead) {
  // /dev/zero is a character device: refused before any read.
  EXPECT_NE(read_error("/dev/zero").find("is not a regular file (a character device)"), std::string::npos);
}

TEST_F(UserFile, ARelativePathIsLookedForBesideTheFileThenInTheDataFolder) {
  const fs::path referrer = write(dir_ / "s/scenario.json", "{}");
  std::string problem = "stale";
  // In the data folder only.
  EXPECT_EQ(resolve_user_path(referrer, kDefaultRobotPath, "robot description", "the scenario", &problem),
            (resource_root() / kDefaultRobotPath).lexically_normal());
  EXPECT_EQ(problem, "");
  // A copy beside the file wins.
  const fs::path copy = write(dir_ / "s" / kDefaultRobotPath, "<robot/>");
  EXPECT_EQ(resolve_user_path(referrer, kDefaultRobotPath, "robot description", "the scenario", &problem), copy);
  // "..", and an absolute path as it is.
  write(dir_ / "mesh.obj", "");
  EXPECT_EQ(resolve_user_path(referrer, "../mesh.obj", "mesh file", "the scenario", &problem), dir_ / "mesh.obj");
  EXPECT_EQ(resolve_user_path(referrer, (dir_ / "s/../mesh.obj").string(), "mesh file", "the scenario", &problem),
            dir_ / "mesh.obj");
}

TEST_F(UserFile, APathFoundNowhereNamesBothPlacesAndAnUnusableOneItsReason) {
  const fs::path referrer = write(dir_ / "sweep.json", "{}");
  std::string problem;
  EXPECT_EQ(resolve_user_path(referrer, "none.json", "scenario", "the sweep file", &problem), fs::path());
  EXPECT_EQ(problem, "scenario \"none.json\" not found: tried " + (dir_ / "none.json").string() +
                         " (beside the sweep file) and " + (resource_root() / "none.json").lexically_normal().string() +
                         " (the project root)");
  fs::create_directories(dir_ / "folder.json");
  EXPECT_EQ(resolve_user_path(referrer, "folder.json", "scenario", "the sweep file", &problem), fs::path());
  EXPECT_EQ(problem, "scenario " + (dir_ / "folder.json").string() + " is a directory");
  EXPECT_EQ(resolve_user_path(referrer, (dir_ / "none.json").string(), "scenario", "the sweep file", &problem),
            fs::path());
  EXPECT_EQ(problem, "scenario not found: " + (dir_ / "none.json").string());
}

}  // namespace
}  // namespace seabed
