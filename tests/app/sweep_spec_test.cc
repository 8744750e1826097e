// The sweep file (app/sweep_spec.cc): the grid's order, random samples that
// are the same everywhere, the overrides of a run, where the scenario is
// looked for, the messages of bad values, and the sweep's id.

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "app/sweep.h"
#include "app/sweep_internal.h"
#include "description/input_error.h"
#include "description/resources.h"
#include "support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;
using namespace sweep_detail;
using nlohmann::json;

class SweepSpecFile : public testing::TestFolder {
 protected:
  SweepSpecFile() : TestFolder("seabed_sweep_spec_") {}
  void SetUp() override {
    TestFolder::SetUp();
    std::ofstream(dir_ / "scenario.json") << R"({"duration_s": 1})";
  }
  std::string error_of(const std::string& text) {
    try {
      load_sweep_text(text, dir_ / "sweep.json");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(SweepSpecFile, AGridIsTheProductInTheFilesOrderTheLastKeyFastest) {
  const SweepSpec s = load_sweep_text(
      R"({"scenario": "scenario.json", "overrides": {"physics.substeps": 4},
          "grid": {"b.x": [1, 2], "a.y": ["p", "q", "r"]}})",
      dir_ / "sweep.json");
  EXPECT_EQ(s.kind, "grid");
  EXPECT_EQ(s.scenario, dir_ / "scenario.json");  // beside the sweep file
  EXPECT_EQ(s.parameters, (std::vector<std::string>{"b.x", "a.y"}));
  ASSERT_EQ(s.values.size(), 6u);
  EXPECT_EQ(s.values[0], (std::vector<json>{1, "p"}));
  EXPECT_EQ(s.values[1], (std::vector<json>{1, "q"}));
  EXPECT_EQ(s.values[5], (std::vector<json>{2, "r"}));
  EXPECT_EQ(sweep_run_overrides(s, 4), (std::vector<std::string>{"physics.substeps=4", "b.x=2", "a.y=\"q\""}));
}

TEST_F(SweepSpecFile, RandomSamplesAreInTheirRangesIntegersForIntegerBoundsAndRepeatable) {
  const std::string text = R"({"scenario": "scenario.json",
      "random": {"seed": 7, "count": 50, "ranges": {"g": [0.8, 1.2], "n": [1, 3]}}})";
  const SweepSpec s = load_sweep_text(text, dir_ / "sweep.json");
  ASSERT_EQ(s.values.size(), 50u);
  std::set<int> integers;
  for (const std::vector<json>& run : s.values) {
    EXPECT_GE(run[0].get<double>(), 0.8);
    EXPECT_LE(run[0].get<double>(), 1.2);
    ASSERT_TRUE(run[1].is_number_integer()) << run[1];
    integers.insert(run[1].get<int>());
  }
  EXPECT_EQ(integers, (std::set<int>{1, 2, 3}));
  EXPECT_EQ(load_sweep_text(text, dir_ / "sweep.json").values, s.values);
  EXPECT_EQ(sweep_id(load_sweep_text(text, dir_ / "sweep.json")), sweep_id(s));
}

TEST_F(SweepSpecFile, TheScenarioIsLookedForInTheDataFolderSecond) {
  const SweepSpec s = load_sweep_text(R"({"scenario": "assets/scenarios/pick.json", "grid": {"duration_s": [1]}})",
                                      dir_ / "sweep.json");
  EXPECT_EQ(s.scenario, (resource_root() / "assets/scenarios/pick.json").lexically_normal());
  EXPECT_EQ(error_of(R"({"scenario": "nowhere.json", "grid": {"duration_s": [1]}})"),
            (dir_ / "sweep.json").string() + ": /scenario: scenario \"nowhere.json\" not found: tried " +
                (dir_ / "nowhere.json").string() + " (beside the sweep file) and " +
                (resource_root() / "nowhere.json").lexically_normal().string() + " (the project root)");
}

TEST_F(SweepSpecFile, BadValuesAreNamedByTheirPointerAndQuoted) {
  const std::string f = (dir_ / "sweep.json").string();
  EXPECT_EQ(error_of(R"({"scenario": "scenario.json", "grid": {"a/b": 3}})"),
            f + ": /grid/a~1b: expected a non-empty array of values, got 3");
  EXPECT_EQ(error_of(R"({"scenario": "scenario.json", "grid": {"x": "text"}})"),
            f + ": /grid/x: expected a non-empty array of values, got the string \"text\"");
  EXPECT_EQ(error_of(R"({"scenario": "scenario.json", "random": {"seed": -1, "count": 1, "ranges": {"x": [0, 1]}}})"),
            f + ": /random/seed: expected an integer in [0, 2^53], got -1");
  EXPECT_EQ(error_of(R"([1, 2])"),
            f + ": expected a JSON object with \"scenario\" and \"grid\" or \"random\", got an array [1,2]");
  EXPECT_EQ(error_of(R"({"scenario": "scenario.json", "grid": {"x": [1]}, "gird": 1})"),
            f + ": /gird: unknown key \"gird\"; keys: scenario, grid, random, overrides, description");
}

TEST_F(SweepSpecFile, TheIdChangesWithTheScenarioTextAndTheRuns) {
  const std::string text = R"({"scenario": "scenario.json", "grid": {"duration_s": [1, 2]}})";
  const std::string id = sweep_id(load_sweep_text(text, dir_ / "sweep.json"));
  EXPECT_EQ(id.size(), 16u);
  EXPECT_NE(sweep_id(load_sweep_text(R"({"scenario": "scenario.json", "grid": {"duration_s": [1, 3]}})",
                                     dir_ / "sweep.json")),
            id);
  std::ofstream(dir_ / "scenario.json", std::ios::trunc) << R"({"duration_s": 2})";
  EXPECT_NE(sweep_id(load_sweep_text(text, dir_ / "sweep.json")), id);
}

TEST(SweepSpec, Fnv1aIsTheStandard64BitHash) {
  EXPECT_EQ(fnv1a(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a("b", fnv1a("a")), fnv1a("ab"));
}

TEST(SweepSpec, IsSweepFileLooksForAGridOrRandomObject) {
  EXPECT_TRUE(is_sweep_file(resource_root() / "assets/sweeps" /
                            fs::directory_iterator(resource_root() / "assets/sweeps")->path().filename()));
  EXPECT_FALSE(is_sweep_file(resource_root() / "assets/scenarios/pick.json"));
  EXPECT_FALSE(is_sweep_file("/nonexistent/sweep.json"));
}

}  // namespace
}  // namespace seabed
