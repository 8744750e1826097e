// `seabed sweep`: shard selection as a function, and the built CLI on a grid
// of four one-second runs (tests/data/sweeps/grid4.json): rows, resuming,
// shards merged against one full run, and bad sweep files.

#include "app/sweep.h"

#include <gtest/gtest.h>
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

TEST(SelectShard, ReadsASlurmArrayTaskRelativeToItsMinimum) {
  const Shard s = select_shard("", 0, env({{"SLURM_ARRAY_TASK_ID", "3"}, {"SLURM_ARRAY_TASK_COUNT", "3"},
                                           {"SLURM_ARRAY_TASK_MIN", "1"}}));
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 3);
  // The option wins over the environment.
  EXPECT_EQ(select_shard("1/2", 0, env({{"SLURM_ARRAY_TASK_ID", "1"}, {"SLURM_ARRAY_TASK_COUNT", "2"}})).index, 0);
}

TEST(SelectShard, ReadsAKubernetesCompletionIndexWithTheGivenCount) {
  const Shard s = select_shard("", 5, env({{"JOB_COMPLETION_INDEX", "4"}}));
  EXPECT_EQ(s.index, 4);
  EXPECT_EQ(s.count, 5);
}

TEST(SelectShard, RejectsMalformedShardsNamingTheOptionOrVariable) {
  const auto field_of = [](const std::string& option, int count, std::map<std::string, std::string> vars) {
    try {
      select_shard(option, count, env(std::move(vars)));
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of("3/2", 0, {}), "--shard");
  EXPECT_EQ(field_of("0/2", 0, {}), "--shard");
  EXPECT_EQ(field_of("2", 0, {}), "--shard");
  EXPECT_EQ(field_of("a/b", 0, {}), "--shard");
  EXPECT_EQ(field_of("", 0, {{"JOB_COMPLETION_INDEX", "1"}}), "--shard-count");
  EXPECT_EQ(field_of("", 2, {{"JOB_COMPLETION_INDEX", "2"}}), "JOB_COMPLETION_INDEX");
  EXPECT_EQ(field_of("", 2, {}), "--shard-count");
  EXPECT_EQ(field_of("", 0, {{"SLURM_ARRAY_TASK_ID", "4"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}),
            "SLURM_ARRAY_TASK_ID");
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

  testing::CliResult seabed(const std::vector<std::string>& args, std::map<std::string, std::string> vars = {}) {
    testing::CliOptions options;
    options.cwd = dir_;
    options.env = std::move(vars);
    return testing::run_seabed(args, options);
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

}  // namespace
}  // namespace seabed
