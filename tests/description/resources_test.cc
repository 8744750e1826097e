// Where the shipped files are (description/resources.cc): the source tree of
// this build, or $SEABED_DATA_DIR when set (refused when it holds no assets/);
// the default robot is there; the version is CMake's.

#include "description/resources.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <regex>

#include "description/input_error.h"
#include "support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;

TEST(Resources, TheRootOfABuildTreeIsItsSourceTreeAndHoldsTheDefaultRobot) {
  if (const char* dir = std::getenv("SEABED_DATA_DIR"); dir != nullptr && *dir != '\0') GTEST_SKIP() << "SEABED_DATA_DIR is set";
  EXPECT_EQ(fs::weakly_canonical(resource_root()), fs::weakly_canonical(SEABED_SOURCE_ROOT));
  EXPECT_TRUE(fs::is_regular_file(resource_root() / kDefaultRobotPath));
  EXPECT_TRUE(fs::is_directory(resource_root() / "assets/scenarios"));
  EXPECT_EQ(&resource_root(), &resource_root());  // found once
}

TEST(Resources, TheVersionIsDotted) {
  EXPECT_TRUE(std::regex_match(seabed_version(), std::regex(R"(\d+\.\d+\.\d+)"))) << seabed_version();
}

class DataDir : public testing::TestFolder {
 protected:
  DataDir() : TestFolder("seabed_resources_") {}
};

// In a child process each: the root is found once per process.
TEST_F(DataDir, SeabedDataDirWinsWhenItHoldsAssets) {
  fs::create_directories(dir_ / "assets");
  EXPECT_EXIT(
      {
        ::setenv("SEABED_DATA_DIR", dir_.c_str(), 1);
        std::_Exit(resource_root() == dir_ ? 3 : 4);
      },
      ::testing::ExitedWithCode(3), "");
}

TEST_F(DataDir, SeabedDataDirWithoutAssetsIsBadInput) {
  EXPECT_EXIT(
      {
        ::setenv("SEABED_DATA_DIR", dir_.c_str(), 1);
        try {
          resource_root();
        } catch (const InputError& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::_Exit(2);
        }
        std::_Exit(0);
      },
      ::testing::ExitedWithCode(2), "SEABED_DATA_DIR: \".*\" holds no assets/ folder");
}

}  // namespace
}  // namespace seabed
