// `seabed run` when the run or its output goes wrong: a diverging period
// leaves no NaN, -nan or null in timeseries.csv, metrics.json or the summary
// (the metrics cover the time up to the divergence), and a run that cannot
// write its files removes what it wrote and exits 2 (app/recorder.h).

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/app/cli_runner.h"
#include "tests/support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kRoot = SEABED_SOURCE_ROOT;
const fs::path kFixture = kRoot / "tests/data/scenarios/pick_short.json";
// An observer gain at the top of its range makes the friction observer unstable
// on the one-second pick: the rotor state goes non-finite at t = 0.3251 s.
const char* const kDiverging = "control.gains.friction_observer_L_per_s=1e4";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// Every null or non-finite number in `j`, by JSON pointer.
void find_nulls(const json& j, const std::string& pointer, std::vector<std::string>* found) {
  if (j.is_null() || (j.is_number_float() && !std::isfinite(j.get<double>()))) found->push_back(pointer);
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) find_nulls(it.value(), pointer + "/" + it.key(), found);
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) find_nulls(j[i], pointer + "/" + std::to_string(i), found);
}

bool has_non_finite_text(const std::string& text) {
  for (const char* bad : {"nan", "NaN", "inf"})
    if (text.find(bad) != std::string::npos) return true;
  return false;
}

class RunOutputs : public testing::TestFolder {
 protected:
  RunOutputs() : TestFolder("seabed_run_outputs_") {}

  testing::CliResult run(const fs::path& out, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"run", kFixture.string(), "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    testing::CliOptions options;
    options.cwd = dir_;
    return testing::run_seabed(args, options);
  }

  // The names in `folder` (none when it is not there).
  std::vector<std::string> names_in(const fs::path& folder) {
    std::vector<std::string> names;
    std::error_code error;
    for (const auto& entry : fs::directory_iterator(folder, error)) names.push_back(entry.path().filename());
    return names;
  }
};

TEST_F(RunOutputs, ADivergingPeriodLeavesNoNanAndTheMetricsCoverTheTimeBeforeIt) {
  const testing::CliResult r = run(dir_ / "d", {"--set", kDiverging});
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("diverged at t = 0.3251 s"), std::string::npos) << r.out;
  EXPECT_FALSE(has_non_finite_text(r.out)) << r.out;

  const std::string csv = testing::read_file(dir_ / "d/timeseries.csv");
  EXPECT_FALSE(has_non_finite_text(csv));
  const std::vector<std::string> rows = lines_of(csv);
  ASSERT_GT(rows.size(), 2u);
  const double last_row_t_s = std::stod(rows.back().substr(0, rows.back().find(',')));
  // The last row is the last finite period, before the divergence.
  EXPECT_LT(last_row_t_s, 0.3251);
  EXPECT_GT(last_row_t_s, 0.324);

  const std::string text = testing::read_file(dir_ / "d/metrics.json");
  const json m = json::parse(text);
  std::vector<std::string> nulls;
  find_nulls(m, "", &nulls);
  EXPECT_TRUE(nulls.empty()) << "null or non-finite at " << (nulls.empty() ? "" : nulls.front()) << " and "
                             << nulls.size() - std::min<std::size_t>(1, nulls.size()) << " more";
  EXPECT_EQ(m["incomplete"], true);
  EXPECT_EQ(m["complete"], false);
  EXPECT_NE(m["diverged"].get<std::string>().find("diverged at t = 0.3251 s"), std::string::npos);
  // The metrics say over what time they were computed: up to the last recorded period.
  EXPECT_DOUBLE_EQ(m["sim_time_s"].get<double>(), last_row_t_s);
  for (const auto& e : m["joint_error_rms_rad"]) EXPECT_TRUE(e.is_number()) << m["joint_error_rms_rad"];
}

// The last file cannot be renamed into place (report.html is a folder there):
// the three files this run wrote before it are removed, no temporary is left,
// and the run exits 2 naming the file and the reason.
TEST_F(RunOutputs, ARunThatCannotWriteItsLastFileRemovesTheOnesItWrote) {
  const fs::path out = dir_ / "o";
  fs::create_directories(out / "report.html");
  const testing::CliResult r = run(out);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot write " + (out / "report.html").string() + ": Is a directory"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
  // Only the folder that was there before.
  EXPECT_EQ(names_in(out), std::vector<std::string>{"report.html"});
  EXPECT_TRUE(fs::is_directory(out / "report.html"));
}

// A full disk: a 64 KiB tmpfs holds metrics.json but not the time series. Needs
// the right to mount (root, or a user namespace); skipped otherwise.
TEST_F(RunOutputs, ARunOnAFullDiskRemovesWhatItWroteAndExitsTwo) {
  const fs::path disk = dir_ / "disk";
  fs::create_directories(disk);
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
  const fs::path out = disk / "o";
  const testing::CliResult r = run(out);
  const std::vector<std::string> left = names_in(disk);
  const std::vector<std::string> left_in_out = names_in(out);
  ::umount(disk.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot write " + (out / "timeseries.csv").string() + ": No space left on device"),
            std::string::npos)
      << r.err;
  // The folder this run made is gone too, with the metrics.json it held.
  EXPECT_TRUE(left.empty()) << left.size() << " entries left, e.g. " << (left.empty() ? "" : left.front());
  EXPECT_TRUE(left_in_out.empty()) << (left_in_out.empty() ? "" : left_in_out.front());
}

// A folder that was there before the run stays, with files of other runs.
TEST_F(RunOutputs, AFailedWriteLeavesOtherFilesInTheFolderAlone) {
  const fs::path out = dir_ / "o";
  fs::create_directories(out / "report.html");
  testing::CliResult r;
  {
    std::ofstream(out / "notes.txt") << "mine\n";
  }
  r = run(out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  std::vector<std::string> names = names_in(out);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"notes.txt", "report.html"}));
  EXPECT_EQ(testing::read_file(out / "notes.txt"), "mine\n");
}

}  // namespace
}  // namespace seabed
