// `seabed bench`: runs the built CLI on a short table-contact run and checks
// the figures are there and consistent with each other. The speed itself is
// not asserted (docs/performance.md has the measured figures).

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/app/cli_runner.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;

testing::CliResult run_bench(const std::vector<std::string>& args, const std::string& name) {
  testing::CliOptions options;
  options.cwd = fs::path(SEABED_BINARY_ROOT) / "tests/app/bench" / name;
  fs::create_directories(options.cwd);
  std::vector<std::string> all = {"bench"};
  all.insert(all.end(), args.begin(), args.end());
  return testing::run_seabed(all, options);
}

TEST(BenchCommand, ReportsConsistentFiguresAsJson) {
  const testing::CliResult result =
      run_bench({"--json", "--repeats", "1", "--sweep-runs", "2", "--set", "duration_s=0.2"}, "json");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json f = nlohmann::json::parse(result.out);
  EXPECT_EQ(f.at("scenario"), "table_contact");
  EXPECT_EQ(f.at("periods"), 200);
  EXPECT_EQ(f.at("substeps"), 8);
  EXPECT_EQ(f.at("adaptive_substeps"), false);
  EXPECT_EQ(f.at("free_periods"), 0);
  const double bare = f.at("bare_us_per_period"), loop = f.at("loop_us_per_period");
  EXPECT_GT(bare, 0.0);
  EXPECT_GT(loop, 0.0);
  EXPECT_NEAR(f.at("bare_over_loop").get<double>(), bare / loop, 1e-9);
  // The parts come from timers in the same run and add up to the loop.
  const nlohmann::json& parts = f.at("parts_us_per_period");
  double sum = 0.0;
  for (const char* part : {"bullet", "drives", "controller", "supervisor", "recorder", "other"}) {
    ASSERT_TRUE(parts.contains(part)) << part;
    sum += parts.at(part).get<double>();
  }
  EXPECT_NEAR(sum, loop, 1e-6 * loop);
  EXPECT_GT(parts.at("bullet").get<double>(), 0.0);
  EXPECT_NEAR(f.at("loop_efficiency").get<double>(), parts.at("bullet").get<double>() / loop, 1e-9);
  EXPECT_GT(f.at("plant_share").get<double>(), f.at("loop_efficiency").get<double>());
  EXPECT_LE(f.at("plant_share").get<double>(), 1.0);
  // Outside the loop: the four files of seabed run, timed apart.
  EXPECT_GT(f.at("output_ms").get<double>(), 0.0);
  EXPECT_GT(f.at("metrics_ms").get<double>(), 0.0);
  EXPECT_LT(f.at("run_real_time_factor").get<double>(), f.at("real_time_factor").get<double>());
  // Simulated time over wall time: 1 ms per period over the loop's cost.
  EXPECT_NEAR(f.at("real_time_factor").get<double>(), 1e3 / loop, 1e-6 * 1e3 / loop);
  const double one = f.at("sweep_1_job_s"), two = f.at("sweep_2_jobs_s");
  EXPECT_GT(one, 0.0);
  EXPECT_GT(two, 0.0);
  EXPECT_NEAR(f.at("sweep_scaling").get<double>(), one / two, 1e-9);
  EXPECT_NEAR(f.at("sweep_runs_per_core_s_1_job").get<double>(), 2.0 / one, 1e-9);
  EXPECT_NEAR(f.at("sweep_runs_per_core_s_2_jobs").get<double>(), 2.0 / (2.0 * two), 1e-9);
  EXPECT_EQ(f.at("targets").at("loop_efficiency"), 0.8);
}

TEST(BenchCommand, PrintsATableNamingEachTarget) {
  const testing::CliResult result = run_bench({"--repeats", "1", "--sweep-runs", "0", "--set", "duration_s=0.1"}, "text");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("loop_efficiency"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("real_time_factor"), std::string::npos) << result.out;
  EXPECT_EQ(result.out.find("sweep_scaling"), std::string::npos) << "no sweep figure with --sweep-runs 0";
}

TEST(BenchCommand, RefusesABadOverrideNamingTheField) {
  const testing::CliResult result = run_bench({"--set", "duration_s=-1"}, "bad");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("/duration_s"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("--set duration_s=-1"), std::string::npos) << result.err;
}

// With adaptive substeps, pick's first 0.3 s (the arm in free motion, 15 cm
// above the table and more) all run at the free count, and the figure says so.
TEST(BenchCommand, CountsThePeriodsAtTheFreeSubstepsWithAdaptiveSubsteps) {
  const fs::path pick = fs::path(SEABED_SOURCE_ROOT) / "assets/scenarios/pick.json";
  const testing::CliResult result =
      run_bench({"--json", "--repeats", "1", "--sweep-runs", "0", "--scenario", pick.string(), "--set",
                 "duration_s=0.3", "--set", "physics.adaptive_substeps=true"},
                "adaptive");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json f = nlohmann::json::parse(result.out);
  EXPECT_EQ(f.at("adaptive_substeps"), true);
  EXPECT_EQ(f.at("periods"), 300);
  EXPECT_EQ(f.at("free_periods"), 300);
}

}  // namespace
}  // namespace seabed
