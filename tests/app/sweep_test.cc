// `seabed sweep`: shard selection as a function, and the built CLI on a grid
// of four one-second runs (tests/data/sweeps/grid4.json): rows, resuming,
// shards merged against one full run, and bad sweep files.

#include "app/sweep.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "description/input_error.h"
#include "tests/app/cli_runner.h"
#include "tests/support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;

const fs::path kRoot = SEABED_SOURCE_ROOT;
const fs::path kGrid = kRoot / "tests/data/sweeps/grid4.json";
const fs::path kRandom = kRoot / "tests/data/sweeps/random3.json";

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  for (const char c : text) {
    if (c == '\n') {
      lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// The CSV's rows without the last column (wall_time_s), which differs from run to run.
std::vector<std::string> without_wall_time(const std::string& csv) {
  std::vector<std::string> rows = split_lines(csv);
  for (std::string& row : rows) row = row.substr(0, row.rfind(','));
  return rows;
}

std::string first_field(const std::string& row) { return row.substr(0, row.find(',')); }

std::function<const char*(const char*)> env(std::map<std::string, std::string> values) {
  return [values = std::move(values)](const char* name) -> const char* {
    const auto it = values.find(name);
    return it == values.end() ? nullptr : it->second.c_str();
  };
}

TEST(SelectShard, TakesKOfMFromTheOptionAsAZeroBasedIndex) {
  const Shard s = select_shard("2/4", 0, env({}));
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 4);
  const Shard all = select_shard("", 0, env({}));
  EXPECT_EQ(all.index, 0);
  EXPECT_EQ(all.count, 1);
}

// Issue 15: the task index is the shard's, whatever the submission. A retry
// of task 2 alone (`sbatch --array=2`) has SLURM_ARRAY_TASK_COUNT=1 and
// SLURM_ARRAY_TASK_MIN=2; it used to run shard 1/1, the whole sweep.
TEST(SelectShard, ASlurmTaskIdIsTheShardIndexWhateverTheArraysCountAndMinimum) {
  const auto retry = env({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "1"}, {"SLURM_ARRAY_TASK_MIN", "2"}});
  Shard s = select_shard("", 4, retry);
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 4);
  s = select_shard("", 0, retry, 4);  // the count from the output folder's manifest
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 4);
  // An array with a gap (--array=0,2,3): task 3 is shard 4/4, not 3/3.
  s = select_shard("", 4, env({{"SLURM_ARRAY_TASK_ID", "3"}, {"SLURM_ARRAY_TASK_COUNT", "3"}}));
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 4);
  // The option wins over the environment: a 1-based array passes --shard "$SLURM_ARRAY_TASK_ID/M".
  s = select_shard("4/4", 0, env({{"SLURM_ARRAY_TASK_ID", "4"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}));
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 4);
}

// A Kubernetes indexed Job retries a failed pod with the same index, so it
// resumes the same shard; the count comes from --shard-count or the manifest.
TEST(SelectShard, AKubernetesCompletionIndexIsTheShardIndexOfTheGivenOrRecordedCount) {
  Shard s = select_shard("", 5, env({{"JOB_COMPLETION_INDEX", "4"}}));
  EXPECT_EQ(s.index, 4);
  EXPECT_EQ(s.count, 5);
  s = select_shard("", 0, env({{"JOB_COMPLETION_INDEX", "4"}}), 5);
  EXPECT_EQ(s.index, 4);
  EXPECT_EQ(s.count, 5);
  s = select_shard("", 5, env({{"JOB_COMPLETION_INDEX", "0"}}), 5);
  EXPECT_EQ(s.index, 0);
}

TEST(SelectShard, RejectsMalformedShardsNamingTheOptionOrVariable) {
  const auto field_of = [](const std::string& option, int count, std::map<std::string, std::string> vars,
                           int recorded = 0) {
    try {
      select_shard(option, count, env(std::move(vars)), recorded);
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of("3/2", 0, {}), "--shard");
  EXPECT_EQ(field_of("0/2", 0, {}), "--shard");
  EXPECT_EQ(field_of("2", 0, {}), "--shard");
  EXPECT_EQ(field_of("a/b", 0, {}), "--shard");
  EXPECT_EQ(field_of("2/4", 3, {}), "--shard-count");
  EXPECT_EQ(field_of("", 0, {{"JOB_COMPLETION_INDEX", "1"}}), "--shard-count");
  EXPECT_EQ(field_of("", 2, {{"JOB_COMPLETION_INDEX", "2"}}), "JOB_COMPLETION_INDEX");
  EXPECT_EQ(field_of("", 2, {}), "--shard-count");
  // Slurm's own count is not the shard count: without --shard-count or a manifest, refused.
  EXPECT_EQ(field_of("", 0, {{"SLURM_ARRAY_TASK_ID", "1"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}), "--shard-count");
  EXPECT_EQ(field_of("", 4, {{"SLURM_ARRAY_TASK_ID", "4"}, {"SLURM_ARRAY_TASK_COUNT", "5"}}), "SLURM_ARRAY_TASK_ID");
  EXPECT_EQ(field_of("", 0, {{"SLURM_ARRAY_TASK_ID", "-1"}}, 4), "SLURM_ARRAY_TASK_ID");
  EXPECT_EQ(field_of("", 3, {{"SLURM_ARRAY_TASK_ID", "1"}}, 4), "--shard-count");
}

TEST(LoadSweep, ExpandsAGridInTheFileOrderWithTheLastParameterFastest) {
  const SweepSpec spec = load_sweep(kGrid);
  EXPECT_EQ(spec.kind, "grid");
  EXPECT_EQ(spec.scenario, (kRoot / "tests/data/scenarios/pick_short.json").lexically_normal());
  ASSERT_EQ(spec.parameters, (std::vector<std::string>{"control.contact_threshold_N", "control.controller"}));
  ASSERT_EQ(spec.values.size(), 4u);
  EXPECT_EQ(sweep_run_overrides(spec, 0),
            (std::vector<std::string>{"sensors.seed=3", "control.contact_threshold_N=5",
                                      "control.controller=\"basic\""}));
  EXPECT_EQ(spec.values[1][1], "extended");
  EXPECT_EQ(spec.values[2][0], 15);
  EXPECT_EQ(spec.values[3][1], "extended");
}

TEST(LoadSweep, DrawsTheSameRandomSamplesEveryTimeWithinTheirRanges) {
  const SweepSpec a = load_sweep(kRandom), b = load_sweep(kRandom);
  ASSERT_EQ(a.values.size(), 3u);
  EXPECT_EQ(a.values, b.values);
  for (const auto& run : a.values) {
    EXPECT_GE(run[0].get<double>(), 0.8);
    EXPECT_LE(run[0].get<double>(), 1.2);
    ASSERT_TRUE(run[1].is_number_integer()) << run[1];  // integer bounds: integer samples
    EXPECT_GE(run[1].get<int>(), 4);
    EXPECT_LE(run[1].get<int>(), 8);
  }
  EXPECT_NE(a.values[0][0], a.values[1][0]);
}

// A folder of its own for each test, removed afterwards.
class SweepCommand : public testing::TestFolder {
 protected:
  SweepCommand() : TestFolder("seabed_sweep_") {}

  testing::CliResult seabed(const std::vector<std::string>& args, std::map<std::string, std::string> vars = {},
                            unsigned long file_size_limit_bytes = 0) {
    testing::CliOptions options;
    options.cwd = dir_;
    options.env = std::move(vars);
    options.file_size_limit_bytes = file_size_limit_bytes;
    return testing::run_seabed(args, options);
  }

  // The fixture's four runs in one job, once per test that compares against it.
  std::string full_run() {
    const testing::CliResult r = seabed({"sweep", kGrid.string(), "--jobs", "2", "--out", (dir_ / "full").string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return testing::read_file(dir_ / "full/sweep.csv");
  }

  // Slurm's variables for task `id` of an array submitted as `count` tasks from `min`.
  static std::map<std::string, std::string> slurm_task(int id, int count, int min) {
    return {{"SLURM_ARRAY_TASK_ID", std::to_string(id)},
            {"SLURM_ARRAY_TASK_COUNT", std::to_string(count)},
            {"SLURM_ARRAY_TASK_MIN", std::to_string(min)}};
  }
};

TEST_F(SweepCommand, WritesOneRowPerRunInRunOrderAndAnInlinedSummaryPage) {
  const testing::CliResult r = seabed({"sweep", kGrid.string(), "--jobs", "2", "--out", (dir_ / "s").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::vector<std::string> rows = split_lines(testing::read_file(dir_ / "s/sweep.csv"));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].rfind("run,control.contact_threshold_N,control.controller,joint_error_rms_norm_rad,", 0), 0u)
      << rows[0];
  EXPECT_NE(rows[0].find(",contact.max_true_force_N,contact.max_estimated_force_N,contact.mode_entered_s,"),
            std::string::npos);
  const char* const expected_starts[] = {"0,5,basic,", "1,5,extended,", "2,15,basic,", "3,15,extended,"};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(rows[k + 1].rfind(expected_starts[k], 0), 0u) << rows[k + 1];
    EXPECT_NE(rows[k + 1].find(",pass,"), std::string::npos) << rows[k + 1];
  }
  // No contact in the fixture, so the threshold changes nothing: runs 0 and 2 agree.
  EXPECT_EQ(without_wall_time(rows[1]).front().substr(4), without_wall_time(rows[3]).front().substr(5));
  const std::string html = testing::read_file(dir_ / "s/sweep.html");
  EXPECT_NE(html.find("var uPlot=function"), std::string::npos);
  EXPECT_NE(html.find("seabed-sweep"), std::string::npos);
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<script[^>]*\ssrc\s*=)", std::regex::icase)));
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
}

TEST_F(SweepCommand, RunAgainSkipsTheRunsAlreadyInTheCsvAndRunsOnlyTheMissingOnes) {
  const std::vector<std::string> args = {"sweep", kGrid.string(), "--out", (dir_ / "s").string()};
  ASSERT_EQ(seabed(args).exit_code, 0);
  const std::string first = testing::read_file(dir_ / "s/sweep.csv");
  testing::CliResult r = seabed(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("4 already in"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 to run"), std::string::npos) << r.out;
  EXPECT_EQ(testing::read_file(dir_ / "s/sweep.csv"), first);  // 4 rows, not 8, untouched

  // A sweep cut short: run 2 missing and a half-written last line.
  std::vector<std::string> rows = split_lines(first);
  std::ofstream(dir_ / "s/sweep.csv", std::ios::trunc)
      << rows[0] << "\n" << rows[1] << "\n" << rows[2] << "\n" << rows[4] << "\n" << rows[3].substr(0, 20);
  r = seabed(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 already in"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 to run"), std::string::npos) << r.out;
  EXPECT_EQ(without_wall_time(testing::read_file(dir_ / "s/sweep.csv")), without_wall_time(first));
}

TEST_F(SweepCommand, TwoShardsMergedEqualOneFullRunWithTwoJobs) {
  ASSERT_EQ(seabed({"sweep", kGrid.string(), "--jobs", "2", "--out", (dir_ / "full").string()}).exit_code, 0);
  // Shard 1 from --shard, shard 2 from a Slurm array task; one job each, into one folder.
  testing::CliResult r = seabed({"sweep", kGrid.string(), "--shard", "1/2", "--out", (dir_ / "sharded").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = seabed({"sweep", kGrid.string(), "--out", (dir_ / "sharded").string()},
             {{"SLURM_ARRAY_TASK_ID", "1"}, {"SLURM_ARRAY_TASK_COUNT", "2"}});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> shard1 = split_lines(testing::read_file(dir_ / "sharded/sweep.shard-1-of-2.csv"));
  const std::vector<std::string> shard2 = split_lines(testing::read_file(dir_ / "sharded/sweep.shard-2-of-2.csv"));
  ASSERT_EQ(shard1.size(), 3u);
  ASSERT_EQ(shard2.size(), 3u);
  EXPECT_EQ(first_field(shard1[1]) + first_field(shard1[2]), "02");  // index % 2 == 0
  EXPECT_EQ(first_field(shard2[1]) + first_field(shard2[2]), "13");
  r = seabed({"sweep", "merge", (dir_ / "merged.csv").string(), (dir_ / "sharded/sweep.shard-2-of-2.csv").string(),
              (dir_ / "sharded/sweep.shard-1-of-2.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(without_wall_time(testing::read_file(dir_ / "merged.csv")),
            without_wall_time(testing::read_file(dir_ / "full/sweep.csv")));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "merged.html"));
}

TEST_F(SweepCommand, MergeRejectsCsvsOfDifferentSweeps) {
  ASSERT_EQ(seabed({"sweep", kGrid.string(), "--shard", "1/2", "--out", (dir_ / "a").string()}).exit_code, 0);
  const fs::path other = dir_ / "other.csv";
  std::ofstream(other) << "run,x,y\n0,1,2\n";
  const testing::CliResult r =
      seabed({"sweep", "merge", (dir_ / "m.csv").string(), (dir_ / "a/sweep.shard-1-of-2.csv").string(), other.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(other.string() + ": "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "m.csv"));
}

struct BadSweep {
  const char* name;
  const char* text;      // the sweep file; "SCENARIO" stands for the fixture's path
  const char* message;   // expected in stderr, after "FILE: "
};

class BadSweepFile : public SweepCommand, public ::testing::WithParamInterface<BadSweep> {};

TEST_P(BadSweepFile, ExitsTwoFromSweepAndValidateWithTheFileFieldAndProblem) {
  std::string text = GetParam().text;
  const std::string fixture = (kRoot / "tests/data/scenarios/pick_short.json").string();
  for (std::size_t at; (at = text.find("SCENARIO")) != std::string::npos;) text.replace(at, 8, fixture);
  const fs::path file = dir_ / "bad.json";
  std::ofstream(file) << text;
  for (const char* command : {"sweep", "validate"}) {
    std::vector<std::string> args = {command, file.string()};
    if (std::string(command) == "sweep") args.insert(args.end(), {"--out", (dir_ / "out").string()});
    const testing::CliResult r = seabed(args);
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.out << r.err;
    EXPECT_EQ(r.err.rfind(file.string() + ": ", 0), 0u) << command << ": " << r.err;
    EXPECT_NE(r.err.find(GetParam().message), std::string::npos)
        << command << ": " << r.err << "\nexpected: " << GetParam().message;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// For test names: the case's name.
void PrintTo(const BadSweep& c, std::ostream* os) { *os << c.name; }

INSTANTIATE_TEST_SUITE_P(
    Corpus, BadSweepFile,
    ::testing::Values(
        BadSweep{"syntax", R"({"scenario": "SCENARIO", "grid": {"duration_s": [1,]}})", "line 1, column"},
        BadSweep{"unknown_key", R"({"scenario": "SCENARIO", "grid": {"duration_s": [1]}, "gird": 1})",
                 "/gird: unknown key \"gird\""},
        BadSweep{"no_scenario", R"({"grid": {"duration_s": [1]}})", "/scenario: expected the path"},
        BadSweep{"missing_scenario", R"({"scenario": "nowhere.json", "grid": {"duration_s": [1]}})",
                 "/scenario: scenario \"nowhere.json\" not found: tried"},
        BadSweep{"grid_and_random",
                 R"({"scenario": "SCENARIO", "grid": {"duration_s": [1]},
                     "random": {"seed": 1, "count": 1, "ranges": {"duration_s": [1, 2]}}})",
                 "expected exactly one of \"grid\" and \"random\""},
        BadSweep{"grid_value_not_array", R"({"scenario": "SCENARIO", "grid": {"duration_s": 1}})",
                 "/grid/duration_s: expected a non-empty array"},
        BadSweep{"grid_empty_array", R"({"scenario": "SCENARIO", "grid": {"duration_s": []}})",
                 "/grid/duration_s: expected a non-empty array"},
        BadSweep{"random_count_zero",
                 R"({"scenario": "SCENARIO", "random": {"seed": 1, "count": 0, "ranges": {"duration_s": [1, 2]}}})",
                 "/random/count: expected an integer in [1, "},
        BadSweep{"random_range_reversed",
                 R"({"scenario": "SCENARIO", "random": {"seed": 1, "count": 2, "ranges": {"duration_s": [2, 1]}}})",
                 "/random/ranges/duration_s: expected [lo, hi]"},
        BadSweep{"random_unknown_key",
                 R"({"scenario": "SCENARIO", "random": {"seed": 1, "count": 2, "ranges": {"duration_s": [1, 2]}, "n": 1}})",
                 "/random/n: unknown key \"n\""},
        BadSweep{"unknown_swept_path", R"({"scenario": "SCENARIO", "grid": {"control.treshold_N": [5]}})",
                 "/grid: run 0 (control.treshold_N=5): "},
        BadSweep{"swept_value_out_of_range", R"({"scenario": "SCENARIO", "grid": {"physics.substeps": [8, 100]}})",
                 "/grid: run 1 (physics.substeps=100): "},
        BadSweep{"bad_override", R"({"scenario": "SCENARIO", "grid": {"duration_s": [1]}, "overrides": {"sensors.seeed": 1}})",
                 "unknown key \"seeed\""},
        // nlohmann keeps the last of two equal keys: the first would be lost without a word.
        BadSweep{"duplicate_top_level_key",
                 R"({"scenario": "SCENARIO", "grid": {"duration_s": [1]}, "scenario": "SCENARIO"})",
                 "/scenario: duplicate key \"scenario\" (each key may appear once)"},
        BadSweep{"duplicate_swept_path", R"({"scenario": "SCENARIO", "grid": {"duration_s": [1], "duration_s": [2]}})",
                 "/grid/duration_s: duplicate key \"duration_s\" (each key may appear once)"},
        BadSweep{"duplicate_override",
                 R"({"scenario": "SCENARIO", "grid": {"duration_s": [1]},
                     "overrides": {"sensors.seed": 1, "sensors.seed": 2}})",
                 "/overrides/sensors.seed: duplicate key \"sensors.seed\""},
        BadSweep{"duplicate_random_range",
                 R"({"scenario": "SCENARIO",
                     "random": {"seed": 1, "count": 2, "ranges": {"duration_s": [1, 2], "duration_s": [2, 3]}}})",
                 "/random/ranges/duration_s: duplicate key \"duration_s\""},
        BadSweep{"duplicate_key_in_a_swept_value",
                 R"({"scenario": "SCENARIO", "grid": {"physics": [{"substeps": 4, "substeps": 8}]}})",
                 "/grid/physics/0/substeps: duplicate key \"substeps\""}),
    [](const ::testing::TestParamInfo<BadSweep>& case_info) { return std::string(case_info.param.name); });

// Before the depth limit (description/json_input.h) a swept value nested
// 100,000 levels crashed validate and sweep (SIGSEGV).
TEST_F(SweepCommand, RefusesJsonNestedPastTheDepthLimitNamingTheFieldAndReadsFiftyLevels) {
  const std::string fixture = (kRoot / "tests/data/scenarios/pick_short.json").string();
  const auto nested = [](std::size_t levels) { return std::string(levels, '[') + std::string(levels, ']'); };
  const fs::path deep = dir_ / "deep.json";
  std::ofstream(deep) << R"({"scenario": ")" << fixture << R"(", "grid": {"name": [)" << nested(100000) << "]}}";
  for (const char* command : {"validate", "sweep"}) {
    std::vector<std::string> args = {command, deep.string()};
    if (std::string(command) == "sweep") args.insert(args.end(), {"--out", (dir_ / "out").string()});
    const testing::CliResult r = seabed(args);
    EXPECT_EQ(r.signal, 0) << command << " crashed";
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.err.substr(0, 400);
    EXPECT_EQ(r.err.rfind(deep.string() + ": /grid/name/0/0/0/", 0), 0u) << command << ": " << r.err.substr(0, 400);
    EXPECT_NE(r.err.find("nested deeper than 64 objects and arrays (at line 1, column "), std::string::npos)
        << command << ": " << r.err.substr(0, 400);
    EXPECT_LT(r.err.size(), 1000u);
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  // Fifty levels (in the free-form description) are a valid sweep.
  const fs::path fifty = dir_ / "fifty.json";
  std::ofstream(fifty) << R"({"scenario": ")" << fixture << R"(", "grid": {"duration_s": [1]}, "description": )"
                       << nested(50) << "}";
  const testing::CliResult r = seabed({"validate", fifty.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("valid sweep of 1 runs"), std::string::npos) << r.out;
}

TEST_F(SweepCommand, BadShardOptionsExitTwo) {
  testing::CliResult r = seabed({"sweep", kGrid.string(), "--shard", "3/2", "--out", (dir_ / "o").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--shard: expected K/M"), std::string::npos) << r.err;
  r = seabed({"sweep", kGrid.string(), "--out", (dir_ / "o").string()}, {{"JOB_COMPLETION_INDEX", "0"}});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--shard-count"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

// A CSV line's fields (quoted fields as RFC 4180 quotes them).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

// Issue 11, case 6: a sweep over a push on link3 into the clamped hand, none
// and 100 N. The pushed run's phantom fails its ISO/TS 15066 limit: its row
// says so in iso_verdict and verdict (no expectation is on the phantom), the
// totals count it and the sweep exits 1. The calm run passes both.
TEST_F(SweepCommand, ARunWhosePhantomFailsItsIsoLimitFailsItsRowAndTheSweep) {
  const fs::path sweep = dir_ / "push.json";
  std::ofstream(sweep) << R"({
    "scenario": ")" << (kRoot / "assets/scenarios/hand_clamp.json").string() << R"(",
    "overrides": {"duration_s": 4, "expect": {}},
    "grid": {"disturbances": [[], [{"body": "link3", "force_N": [0, 0, -150], "start_s": 3.0, "end_s": 3.5}]]}
  })";
  const testing::CliResult r = seabed({"sweep", sweep.string(), "--jobs", "2", "--out", (dir_ / "s").string()});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("(1 not passing, 1 over an ISO/TS 15066 limit)"), std::string::npos) << r.out;
  const std::vector<std::string> rows = split_lines(testing::read_file(dir_ / "s/sweep.csv"));
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<std::string> header = csv_fields(rows[0]);
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t iso = column("iso_verdict"), verdict = column("verdict"), safe = column("safety.pass"),
                    failed = column("failed_expectations");
  ASSERT_LT(failed, header.size()) << rows[0];
  const std::vector<std::string> calm = csv_fields(rows[1]), pushed = csv_fields(rows[2]);
  ASSERT_EQ(calm.size(), header.size());
  ASSERT_EQ(pushed.size(), header.size());
  EXPECT_EQ(calm[iso], "pass");
  EXPECT_EQ(calm[safe], "1");
  EXPECT_EQ(calm[verdict], "pass") << calm[failed];
  EXPECT_EQ(pushed[iso], "fail");
  EXPECT_EQ(pushed[safe], "0");
  EXPECT_EQ(pushed[verdict], "fail");
  EXPECT_NE(pushed[failed].find("ISO/TS 15066 limit exceeded: phantom hand"), std::string::npos) << pushed[failed];
}

// Without phantoms the ISO verdict is "none" (the fixture's grid of four).
TEST_F(SweepCommand, TheIsoVerdictIsNoneWithoutPhantoms) {
  ASSERT_EQ(seabed({"sweep", kGrid.string(), "--jobs", "2", "--out", (dir_ / "g").string()}).exit_code, 0);
  const std::vector<std::string> rows = split_lines(testing::read_file(dir_ / "g/sweep.csv"));
  const std::vector<std::string> header = csv_fields(rows.at(0));
  const std::size_t iso =
      static_cast<std::size_t>(std::find(header.begin(), header.end(), "iso_verdict") - header.begin());
  ASSERT_LT(iso, header.size());
  for (std::size_t k = 1; k < rows.size(); ++k) EXPECT_EQ(csv_fields(rows[k])[iso], "none") << rows[k];
}

// --- issue 15: sweeps across machines that lose nothing ----------------------------

// An array with a gap (--array=0,2,3 of a 4-shard sweep) used to run as a
// 3-way split and lose runs 1 and (4k+1); a one-task retry ran the whole
// sweep. Now each task runs its own shard, merge names what is missing, and
// `sbatch --array=1` (Slurm: ID 1, COUNT 1, MIN 1) fills it in, without
// --shard-count, from the manifest.
TEST_F(SweepCommand, AGapArrayRunsEachTasksOwnShardAndAOneTaskRetryRunsTheMissingOne) {
  const std::string full = full_run();
  const std::string out = (dir_ / "o").string();
  for (const int task : {0, 2, 3}) {
    const testing::CliResult r = seabed({"sweep", kGrid.string(), "--shard-count", "4", "--out", out},
                                        slurm_task(task, 3, 0));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("shard " + std::to_string(task + 1) + "/4: 1 runs"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir_ / "o/sweep.shard-2-of-4.csv"));
  const std::vector<std::string> merge = {"sweep", "merge", (dir_ / "o/sweep.csv").string(),
                                          (dir_ / "o/sweep.shard-1-of-4.csv").string(),
                                          (dir_ / "o/sweep.shard-3-of-4.csv").string(),
                                          (dir_ / "o/sweep.shard-4-of-4.csv").string()};
  testing::CliResult r = seabed(merge);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("1 of 4 runs missing (runs 1)"), std::string::npos) << r.err;
  r = seabed({"sweep", "status", out});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("sweep.shard-2-of-4.csv              0        1  1 (not started)"), std::string::npos) << r.out;

  r = seabed({"sweep", kGrid.string(), "--out", out}, slurm_task(1, 1, 1));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("shard 2/4: 1 runs"), std::string::npos) << r.out;
  std::vector<std::string> all = merge;
  all.push_back((dir_ / "o/sweep.shard-2-of-4.csv").string());
  r = seabed(all);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(without_wall_time(testing::read_file(dir_ / "o/sweep.csv")), without_wall_time(full));
  EXPECT_EQ(seabed({"sweep", "status", out}).exit_code, 0);
  // A task past the last shard fails clearly, and so does an unsharded run into the sharded folder.
  r = seabed({"sweep", kGrid.string(), "--out", out}, slurm_task(4, 5, 0));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("SLURM_ARRAY_TASK_ID: 4 is not a shard of 4"), std::string::npos) << r.err;
  r = seabed({"sweep", kGrid.string(), "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("sweep.manifest.json: /shard_count: the folder's sweep is split 4 ways"), std::string::npos)
      << r.err;
}

// Shards of a 2-way and a 3-way split of the same sweep used to merge into
// one result (exit 0).
TEST_F(SweepCommand, MergeRefusesShardsOfDifferentSplits) {
  ASSERT_EQ(seabed({"sweep", kGrid.string(), "--shard", "1/2", "--out", (dir_ / "two").string()}).exit_code, 0);
  ASSERT_EQ(seabed({"sweep", kGrid.string(), "--shard", "2/3", "--out", (dir_ / "three").string()}).exit_code, 0);
  ASSERT_EQ(seabed({"sweep", kGrid.string(), "--shard", "3/3", "--out", (dir_ / "three").string()}).exit_code, 0);
  // One folder holds one split.
  testing::CliResult r = seabed({"sweep", kGrid.string(), "--shard", "2/2", "--out", (dir_ / "three").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("split 3 ways; this task is shard 2/2"), std::string::npos) << r.err;
  r = seabed({"sweep", "merge", (dir_ / "m.csv").string(), (dir_ / "two/sweep.shard-1-of-2.csv").string(),
              (dir_ / "three/sweep.shard-2-of-3.csv").string(), (dir_ / "three/sweep.shard-3-of-3.csv").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("sweep.shard-2-of-3.csv: is of a 3-way split"), std::string::npos) << r.err;
  // Without the manifests (the CSVs copied into one folder), the names tell the splits apart.
  fs::create_directories(dir_ / "copied");
  fs::copy_file(dir_ / "two/sweep.shard-1-of-2.csv", dir_ / "copied/sweep.shard-1-of-2.csv");
  fs::copy_file(dir_ / "three/sweep.shard-2-of-3.csv", dir_ / "copied/sweep.shard-2-of-3.csv");
  r = seabed({"sweep", "merge", (dir_ / "m.csv").string(), (dir_ / "copied/sweep.shard-1-of-2.csv").string(),
              (dir_ / "copied/sweep.shard-2-of-3.csv").string(), "--partial"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is a shard of a 3-way split"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "m.csv"));
}

// Merge used to write the rows it had and exit 0 with runs missing.
TEST_F(SweepCommand, MergeOfAnIncompleteResultListsTheMissingRunsAndWritesNothingUnlessPartial) {
  ASSERT_EQ(seabed({"sweep", kGrid.string(), "--shard", "1/2", "--out", (dir_ / "o").string()}).exit_code, 0);
  const std::vector<std::string> merge = {"sweep", "merge", (dir_ / "m.csv").string(),
                                          (dir_ / "o/sweep.shard-1-of-2.csv").string()};
  testing::CliResult r = seabed(merge);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("incomplete: 2 of 4 runs missing (runs 1, 3); nothing written"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "m.csv"));
  std::vector<std::string> partial = merge;
  partial.push_back("--partial");
  r = seabed(partial);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("--partial: 2 of 4 runs missing (runs 1, 3)"), std::string::npos) << r.err;
  EXPECT_EQ(split_lines(testing::read_file(dir_ / "m.csv")).size(), 3u);
  // Without a manifest the run count comes from --sweep; without either, merge does not guess.
  fs::create_directories(dir_ / "bare");
  fs::copy_file(dir_ / "o/sweep.shard-1-of-2.csv", dir_ / "bare/sweep.shard-1-of-2.csv");
  r = seabed({"sweep", "merge", (dir_ / "m2.csv").string(), (dir_ / "bare/sweep.shard-1-of-2.csv").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--sweep: no sweep.manifest.json beside the inputs"), std::string::npos) << r.err;
  r = seabed({"sweep", "merge", (dir_ / "m2.csv").string(), (dir_ / "bare/sweep.shard-1-of-2.csv").string(),
              "--sweep", kGrid.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("(runs 1, 3)"), std::string::npos) << r.err;
}

// The documented merge used to overwrite a complete 12-row sweep.csv with the
// 10 rows of the shards.
TEST_F(SweepCommand, MergeNeverReplacesAResultThatHoldsRunsTheInputsDoNot) {
  const std::string full = full_run();
  ASSERT_EQ(seabed({"sweep", kGrid.string(), "--shard", "1/2", "--out", (dir_ / "o").string()}).exit_code, 0);
  const fs::path result = dir_ / "result.csv";
  fs::copy_file(dir_ / "full/sweep.csv", result);
  testing::CliResult r = seabed({"sweep", "merge", result.string(),
                                 (dir_ / "o/sweep.shard-1-of-2.csv").string(), "--partial"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("result.csv: holds runs the inputs do not (1, 3): merging would lose them"),
            std::string::npos) << r.err;
  EXPECT_EQ(testing::read_file(result), full);
  // Listed among the inputs, it merges (its rows agree with the shard's).
  r = seabed({"sweep", "merge", result.string(), result.string(), (dir_ / "o/sweep.shard-1-of-2.csv").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(without_wall_time(testing::read_file(result)), without_wall_time(full));
}

// Issue 19 item 4: after the grid was edited, resume kept the old values of
// the runs whose index was already in the CSV, and a foreign row 999.
TEST_F(SweepCommand, ResumeRefusesRowsThatAreNotThisSweepsUntilToldToStartOver) {
  const std::string out = (dir_ / "o").string();
  ASSERT_EQ(seabed({"sweep", kGrid.string(), "--out", out}).exit_code, 0);
  const std::string before = testing::read_file(dir_ / "o/sweep.csv");
  const fs::path edited = dir_ / "edited.json";
  std::ofstream(edited) << R"({"scenario": ")" << (kRoot / "tests/data/scenarios/pick_short.json").string()
                        << R"(", "grid": {"control.contact_threshold_N": [5, 16], "control.controller": ["basic", "extended"]},
                        "overrides": {"sensors.seed": 3}})";
  testing::CliResult r = seabed({"sweep", edited.string(), "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("sweep.manifest.json: /sweep_id: the folder holds results of another sweep"), std::string::npos)
      << r.err;
  EXPECT_EQ(testing::read_file(dir_ / "o/sweep.csv"), before);
  // A folder of an older seabed (no manifest): the rows' values are checked one by one.
  fs::remove(dir_ / "o/sweep.manifest.json");
  std::ofstream(dir_ / "o/sweep.csv", std::ios::app) << "999" << split_lines(before)[1].substr(1) << "\n";
  r = seabed({"sweep", edited.string(), "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("3 rows are not this sweep's: run 2 has control.contact_threshold_N = 15, the sweep 16; "
                       "run 3 has control.contact_threshold_N = 15, the sweep 16; run 999 is not a run of this sweep"),
            std::string::npos) << r.err;
  r = seabed({"sweep", edited.string(), "--out", out, "--restart"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("--restart: the earlier results are in "), std::string::npos) << r.out;
  const std::vector<std::string> rows = split_lines(testing::read_file(dir_ / "o/sweep.csv"));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[3].rfind("2,16,basic,", 0), 0u) << rows[3];
  // The old results are kept, moved aside.
  std::size_t kept = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir_ / "o"))
    if (e.is_directory() && e.path().filename().string().rfind("replaced-", 0) == 0)
      kept += fs::exists(e.path() / "sweep.csv") ? 1 : 0;
  EXPECT_EQ(kept, 1u);
  // --restart in a batch task would discard the other tasks' rows.
  r = seabed({"sweep", edited.string(), "--out", out, "--restart", "--shard-count", "2"}, slurm_task(0, 2, 0));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--restart: not in a batch task"), std::string::npos) << r.err;
}

// Issue 19 item 3: a 0-byte CSV (a write cut off by a full disk) blocked
// every resume ("its columns are not this sweep's ()").
TEST_F(SweepCommand, AZeroByteOrCutHeaderCsvIsResumedAsAnEmptyOne) {
  fs::create_directories(dir_ / "o");
  std::ofstream(dir_ / "o/sweep.csv").close();
  testing::CliResult r = seabed({"sweep", kGrid.string(), "--out", (dir_ / "o").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(split_lines(testing::read_file(dir_ / "o/sweep.csv")).size(), 5u);
  fs::create_directories(dir_ / "p");
  std::ofstream(dir_ / "p/sweep.csv") << "run,control.contact";
  r = seabed({"sweep", kGrid.string(), "--out", (dir_ / "p").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(split_lines(testing::read_file(dir_ / "p/sweep.csv")).size(), 5u);
}

// Issue 19 item 3: on a full disk the sweep printed "pass" for every run,
// wrote a 0-byte CSV and crashed. A file-size limit stands in for the full
// disk (writes past it fail with EFBIG, as ENOSPC would): the sweep stops at
// the first row it cannot write, exits 2 naming the file, keeps the rows
// before, and the same command later runs only the rest.
TEST_F(SweepCommand, AWriteFailureStopsTheSweepAtOnceAndKeepsTheRowsBefore) {
  const std::string full = full_run();
  const std::vector<std::string> lines = split_lines(full);
  // Room for the header and two rows; the third row does not fit.
  const unsigned long limit = lines[0].size() + lines[1].size() + lines[2].size() + 3 + 40;
  ASSERT_LT(limit + 40, lines[0].size() + lines[1].size() + lines[2].size() + lines[3].size() + 4);
  const std::vector<std::string> args = {"sweep", kGrid.string(), "--out", (dir_ / "o").string()};
  testing::CliResult r = seabed(args, {}, limit);
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot write " + (dir_ / "o/sweep.csv").string() + ": File too large"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("the 2 runs recorded before are kept"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("[3/4]"), std::string::npos) << r.out;  // not reported done
  const std::vector<std::string> kept = split_lines(testing::read_file(dir_ / "o/sweep.csv"));
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(without_wall_time(kept[2]), without_wall_time(lines[2]));
  r = seabed(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 already in"), std::string::npos) << r.out;
  EXPECT_EQ(without_wall_time(testing::read_file(dir_ / "o/sweep.csv")), without_wall_time(full));
}

// Issue 19 item 2: a symlink loop or an over-long name as the scenario, or a
// symlink loop as the sweep CSV, aborted with an uncaught filesystem_error
// (exit 134); a folder or a FIFO was "not found".
TEST_F(SweepCommand, AScenarioOrCsvThatIsNotAReadableFileIsNamedWithItsReason) {
  fs::create_symlink(dir_ / "loop_a.json", dir_ / "loop_b.json");
  fs::create_symlink(dir_ / "loop_b.json", dir_ / "loop_a.json");
  fs::create_directories(dir_ / "folder.json");
  ASSERT_EQ(::mkfifo((dir_ / "fifo.json").c_str(), 0644), 0);
  const struct {
    std::string scenario, reason;
  } cases[] = {{"loop_a.json", "too many levels of symbolic links"},
               {"folder.json", "is a directory"},
               {"fifo.json", "is not a regular file (a FIFO)"},
               {std::string(5000, 'x') + ".json", "file name too long"}};
  for (const auto& c : cases) {
    const fs::path sweep = dir_ / "s.json";
    std::ofstream(sweep, std::ios::trunc) << R"({"scenario": ")" << c.scenario << R"(", "grid": {"duration_s": [1]}})";
    for (const char* command : {"validate", "sweep"}) {
      std::vector<std::string> args = {command, sweep.string()};
      if (std::string(command) == "sweep") args.insert(args.end(), {"--out", (dir_ / "o").string()});
      const testing::CliResult r = seabed(args);
      EXPECT_EQ(r.signal, 0) << command << " " << c.reason;
      EXPECT_EQ(r.exit_code, 2) << command << " " << c.reason << ": " << r.err.substr(0, 300);
      EXPECT_NE(r.err.find(sweep.string() + ": /scenario: "), std::string::npos) << r.err.substr(0, 300);
      EXPECT_NE(r.err.find(c.reason), std::string::npos) << command << ": " << r.err.substr(0, 300);
    }
  }
  fs::create_directories(dir_ / "c");
  fs::create_symlink(dir_ / "c/sweep.csv", dir_ / "c/sweep.csv");
  const testing::CliResult r = seabed({"sweep", kGrid.string(), "--out", (dir_ / "c").string()});
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("sweep.csv: too many levels of symbolic links"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace seabed
