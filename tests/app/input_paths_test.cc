// Paths from the user that exist but cannot be read (a folder, a FIFO, a
// device, a symlink loop, a name too long, a file over the size limit): the
// built `seabed validate` / `seabed run` exits 2 and names the path and the
// reason, never "not found" and never a crash (description/user_file.h).

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/app/cli_runner.h"
#include "tests/support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;

const fs::path kRoot = SEABED_SOURCE_ROOT;
const fs::path kBioRob = kRoot / "assets/robots/biorob_x5";

const char* const kMinimalBody =
    R"("duration_s": 0.01,
       "trajectory": {"start_q_deg": [0, 30, 60, 90], "waypoints": [{"q_deg": [0, 40, 60, 80]}]})";

std::string scenario_with(const std::string& extra) {
  return std::string(R"({"name": "paths", )") + kMinimalBody + (extra.empty() ? "" : ", " + extra) + "}";
}

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

class InputPaths : public testing::TestFolder {
 protected:
  InputPaths() : TestFolder("seabed_paths_") {}

  testing::CliResult seabed(const std::vector<std::string>& args) {
    testing::CliOptions options;
    options.cwd = dir_;
    return testing::run_seabed(args, options);
  }

  // `seabed validate PATH` exits 2 with "PATH: REASON" and no "not found".
  void expect_refused(const fs::path& path, const std::string& reason, const std::string& command = "validate") {
    std::vector<std::string> args = {command, path.string()};
    if (command == "run") args.insert(args.end(), {"--out", (dir_ / "out").string()});
    const testing::CliResult r = seabed(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(path.string() + ": " + reason), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("not found"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  }

  // A copy of the BioRob X5 description in dir_/robot/, to break one file of.
  fs::path copy_robot() {
    const fs::path robot = dir_ / "robot";
    fs::create_directories(robot);
    fs::copy(kBioRob / "biorob_x5.urdf", robot);
    fs::copy(kBioRob / "biorob_x5.drives.json", robot);
    fs::copy(kBioRob / "meshes", robot / "meshes");
    return robot;
  }
};

TEST_F(InputPaths, AScenarioThatIsAFolderIsReportedAsOne) {
  fs::create_directories(dir_ / "folder.json");
  expect_refused(dir_ / "folder.json", "is a directory");
  expect_refused(dir_ / "folder.json", "is a directory", "run");
}

TEST_F(InputPaths, AScenarioThatIsAFifoIsRefusedWithoutWaitingForAWriter) {
  ASSERT_EQ(::mkfifo((dir_ / "fifo.json").c_str(), 0644), 0);
  expect_refused(dir_ / "fifo.json", "is not a regular file (a FIFO)");
  expect_refused(dir_ / "fifo.json", "is not a regular file (a FIFO)", "run");
}

TEST_F(InputPaths, DevZeroIsRefusedAsADevice) {
  expect_refused("/dev/zero", "is not a regular file (a character device)");
}

TEST_F(InputPaths, ASymlinkLoopIsNamed) {
  fs::create_symlink(dir_ / "b.json", dir_ / "a.json");
  fs::create_symlink(dir_ / "a.json", dir_ / "b.json");
  expect_refused(dir_ / "a.json", "too many levels of symbolic links");
  expect_refused(dir_ / "a.json", "too many levels of symbolic links", "run");
}

TEST_F(InputPaths, AnOverLongNameIsNamed) {
  expect_refused(dir_ / (std::string(300, 'x') + ".json"), "file name too long");
}

TEST_F(InputPaths, AMissingScenarioIsStillNoSuchFile) {
  expect_refused(dir_ / "none.json", "no such file");
}

TEST_F(InputPaths, AFileOverTheSizeLimitIsRefusedWithTheLimit) {
  // Sparse: 65 MiB of nothing costs no disk.
  const fs::path big = dir_ / "big.json";
  std::ofstream(big) << "{";
  fs::resize_file(big, std::uintmax_t{65} << 20);
  expect_refused(big, "is larger than 64 MiB, the limit for an input file");
}

TEST_F(InputPaths, ARobotThatIsAFolderIsNotReportedAsMissing) {
  fs::create_directories(dir_ / "robot.urdf");
  write(dir_ / "s.json", scenario_with(R"("robot": ")" + (dir_ / "robot.urdf").string() + R"(")"));
  const testing::CliResult r = seabed({"validate", (dir_ / "s.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("/robot"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((dir_ / "robot.urdf").string() + " is a directory"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("not found"), std::string::npos) << r.err;
}

TEST_F(InputPaths, AnObstacleMeshThatIsAFifoIsNamed) {
  ASSERT_EQ(::mkfifo((dir_ / "rock.obj").c_str(), 0644), 0);
  write(dir_ / "s.json",
        scenario_with(R"("world": {"obstacles": [{"name": "rock", "shape": "mesh", "mesh": "rock.obj"}]})"));
  const testing::CliResult r = seabed({"validate", (dir_ / "s.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("/world/obstacles/0/mesh"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((dir_ / "rock.obj").string() + " is not a regular file (a FIFO)"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("not found"), std::string::npos) << r.err;
}

TEST_F(InputPaths, DriveDataThatIsAFolderIsNamed) {
  const fs::path robot = copy_robot();
  fs::remove(robot / "biorob_x5.drives.json");
  fs::create_directories(robot / "biorob_x5.drives.json");
  write(dir_ / "s.json", scenario_with(R"("robot": "robot/biorob_x5.urdf")"));
  const testing::CliResult r = seabed({"validate", (dir_ / "s.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((robot / "biorob_x5.drives.json").string() + ": cannot read the drive data file: is a directory"),
            std::string::npos)
      << r.err;
}

TEST_F(InputPaths, AUrdfMeshThatIsAFolderIsNamed) {
  const fs::path robot = copy_robot();
  fs::remove(robot / "meshes/link2.obj");
  fs::create_directories(robot / "meshes/link2.obj");
  write(dir_ / "s.json", scenario_with(R"("robot": "robot/biorob_x5.urdf")"));
  const testing::CliResult r = seabed({"validate", (dir_ / "s.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("meshes/link2.obj' is a directory"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("does not exist"), std::string::npos) << r.err;
}

TEST_F(InputPaths, HoldNamesARobotThatIsAFifo) {
  ASSERT_EQ(::mkfifo((dir_ / "arm.urdf").c_str(), 0644), 0);
  const testing::CliResult r = seabed({"hold", "--robot", (dir_ / "arm.urdf").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((dir_ / "arm.urdf").string() + ": cannot read the URDF file: is not a regular file (a FIFO)"),
            std::string::npos)
      << r.err;
}

TEST_F(InputPaths, ServeNamesARootThatIsASymlinkLoop) {
  fs::create_symlink(dir_ / "b", dir_ / "a");
  fs::create_symlink(dir_ / "a", dir_ / "b");
  const testing::CliResult r = seabed({"serve", "--root", (dir_ / "a").string(), "--port", "0"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((dir_ / "a").string() + ": --root: expected the project folder"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Too many levels of symbolic links"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace seabed
