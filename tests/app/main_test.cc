// The seabed command line (cli/main.cc), run as the built binary: its
// subcommands, the exit codes of good and bad input, what goes to stdout and
// to stderr. The commands' own tests are run_command_test.cc, sweep_test.cc,
// bench_command_test.cc and tests/web/serve_command_test.cc.

#include <gtest/gtest.h>

#include <fstream>

#include "support/test_folder.h"
#include "tests/app/cli_runner.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;

class Main : public testing::TestFolder {
 protected:
  Main() : TestFolder("seabed_main_") {}
  testing::CliResult seabed(const std::vector<std::string>& args) {
    testing::CliOptions options;
    options.cwd = dir_;
    return testing::run_seabed(args, options);
  }
  const std::string pick_ = std::string(SEABED_SOURCE_ROOT) + "/assets/scenarios/pick.json";
};

TEST_F(Main, HelpListsTheSubcommandsAndExitsZero) {
  const testing::CliResult r = seabed({"--help"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* command : {"run", "sweep", "validate", "serve", "hold", "bench"})
    EXPECT_NE(r.out.find(command), std::string::npos) << command;
}

TEST_F(Main, ValidateSaysWhatTheFileIsOnStdout) {
  const testing::CliResult r = seabed({"validate", pick_});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, pick_ + ": valid scenario 'pick'\n");
  EXPECT_EQ(r.err, "");
}

TEST_F(Main, BadInputExitsTwoWithFileFieldAndProblemOnStderrAlone) {
  std::ofstream(dir_ / "bad.json") << R"({"name": "bad", "duration_s": -1})";
  const testing::CliResult r = seabed({"validate", (dir_ / "bad.json").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind((dir_ / "bad.json").string() + ": /duration_s: ", 0), 0u) << r.err;
  EXPECT_EQ(r.out, "");
  const testing::CliResult set = seabed({"validate", pick_, "--set", "physics.substeps=100"});
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_NE(set.err.find("(set by --set physics.substeps=100)"), std::string::npos) << set.err;
}

TEST_F(Main, AnUnknownOptionOrAControllerNotOfTheListExitsTwo) {
  EXPECT_EQ(seabed({"run", pick_, "--no-such-option"}).exit_code, 2);
  const testing::CliResult r = seabed({"run", pick_, "--controller", "fancy"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--controller"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("{basic,extended}"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Main, VersionNamesTheDataFolder) {
  const testing::CliResult r = seabed({"--version"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("seabed ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("(data folder: "), std::string::npos) << r.out;
}

TEST_F(Main, HoldRunsThePlantAloneOnTheDefaultRobotAndPrintsWhereItEnded) {
  const testing::CliResult r = seabed({"hold", "--duration", "0.05"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("seabed hold: biorob_x5, 8 substeps of 125 us, motors holding their start torque\n", 0), 0u)
      << r.out;
  EXPECT_NE(r.out.find("simulated 0.050 s"), std::string::npos) << r.out;
  const testing::CliResult none = seabed({"hold", "--duration", "0"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("--duration: expected at least one control period"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace seabed
