// The judging and printing of the paper reproduction (tools/reproduce.h, used
// by tools/reproduce.cc): the claims table's rows, the due times of the
// payload lift's stop points, claim 7's check and the observer's table, on
// hand-built inputs. The study itself runs for many minutes and writes
// docs/paper-reproduction.md; these pin its format and its arithmetic.
#include "tools/reproduce.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/tools/tool_runner.h"

namespace seabed::reproduction {
namespace {

Waypoint segment(const std::string& name, double duration_s, bool stop, double dwell_s = 0.0) {
  Waypoint w;
  w.name = name;
  w.duration_s = duration_s;
  w.stop = stop;
  w.dwell_s = dwell_s;
  return w;
}

StopPointRecord record(const std::string& name, double planned_s, double reached_s) {
  StopPointRecord r;
  r.name = name;
  r.planned_s = planned_s;
  r.reached_s = reached_s;
  return r;
}

TEST(ReproduceClaims, RowsAreNumberedFromOneAndSayWhetherTheClaimReproduces) {
  const std::vector<Claim> claims = {{"first claim", "1.5x", true}, {"second claim", "0.2 mm", false}};
  EXPECT_EQ(claim_rows(claims),
            "| 1 | first claim | 1.5x | yes |\n"
            "| 2 | second claim | 0.2 mm | **no** |\n");
  EXPECT_EQ(claim_rows({}), "");
}

TEST(ReproduceStopGates, AStopPointOnTimeIsDueAtItsPlannedTime) {
  // Start at 0: a free segment of 1 s with a dwell of 0.5 s, then the stop
  // point "grasp" 2 s later: due and planned at 3.5 s.
  const std::vector<Waypoint> waypoints = {segment("approach", 1.0, false, 0.5), segment("grasp", 2.0, true)};
  const StopGate g = stop_gate(waypoints, {record("grasp", 3.5, 3.6)}, "grasp");
  EXPECT_DOUBLE_EQ(g.due_s, 3.5);
  EXPECT_DOUBLE_EQ(g.planned_s, 3.5);
  EXPECT_DOUBLE_EQ(g.reached_s, 3.6);
  EXPECT_EQ(stop_gate_text("grasp", g), "grasp 3.60 s (planned 3.50); ");
}

TEST(ReproduceStopGates, ALateGateDelaysTheNextStopPointByItsDelayAndDwell) {
  // "grasp" due at 2 s opens at 2.5 s; with its 0.25 s dwell the 1 s segment
  // to "top" starts at 2.75 s: due at 3.75 s, planned at 3.25 s.
  const std::vector<Waypoint> waypoints = {segment("grasp", 2.0, true, 0.25), segment("top", 1.0, true)};
  const std::vector<StopPointRecord> records = {record("grasp", 2.0, 2.5), record("top", 3.25, 4.0)};
  const StopGate top = stop_gate(waypoints, records, "top");
  EXPECT_DOUBLE_EQ(top.due_s, 3.75);
  EXPECT_DOUBLE_EQ(top.reached_s, 4.0);
  EXPECT_EQ(stop_gate_text("top", top), "top 4.00 s (planned 3.25, due 3.75); ");
  // A gate that opens early does not make the next one due earlier.
  const StopGate early = stop_gate(waypoints, {record("grasp", 2.0, 1.5), record("top", 3.25, 3.3)}, "top");
  EXPECT_DOUBLE_EQ(early.due_s, 3.25);
}

TEST(ReproduceStopGates, AfterAGateThatNeverOpenedNothingIsDue) {
  const std::vector<Waypoint> waypoints = {segment("grasp", 2.0, true), segment("lift", 1.0, false),
                                           segment("release", 1.0, true)};
  const std::vector<StopPointRecord> records = {record("grasp", 2.0, -1.0), record("release", 4.0, -1.0)};
  const StopGate release = stop_gate(waypoints, records, "release");
  EXPECT_LT(release.due_s, 0.0);
  EXPECT_EQ(stop_gate_text("release", release), "release never (planned 4.00, never due); ");
  // A name that is no stop point: nothing reached, due or planned.
  const StopGate none = stop_gate(waypoints, records, "lift");
  EXPECT_LT(none.reached_s, 0.0);
  EXPECT_LT(none.due_s, 0.0);
  EXPECT_EQ(none.planned_s, 0.0);
}

TEST(ReproduceLiftClaim, HoldsWhenTheExtendedControllerIsOnTimeAndTheBasicOneLater) {
  const StopGate top{5.6, 5.3, 5.3}, release{8.0, 8.0, 8.0};
  EXPECT_TRUE(lift_claim_holds(top, release, StopGate{6.5, 5.3, 5.3}));
  EXPECT_TRUE(lift_claim_holds(top, release, StopGate{-1.0, 5.3, 5.3}));  // basic never reached the top
  // The basic controller no later after its due time than the extended one.
  EXPECT_FALSE(lift_claim_holds(top, release, StopGate{5.5, 5.3, 5.3}));
  // The extended controller more than 0.5 s after its due time.
  EXPECT_FALSE(lift_claim_holds(StopGate{5.81, 5.3, 5.3}, release, StopGate{-1.0, 5.3, 5.3}));
  // The top or the release point never reached.
  EXPECT_FALSE(lift_claim_holds(StopGate{-1.0, 5.3, 5.3}, release, StopGate{-1.0, 5.3, 5.3}));
  EXPECT_FALSE(lift_claim_holds(top, StopGate{-1.0, 8.0, 8.0}, StopGate{-1.0, 5.3, 5.3}));
}

TEST(ReproduceObserverTable, OneRowPerModelErrorWithTheForceToATenthOfANewton) {
  EXPECT_EQ(false_force_rows({{"nominal", 3.14159}, {"gravity x2", 27.96}}),
            "| nominal | 3.1 |\n| gravity x2 | 28.0 |\n");
}

// The generator's command line: one optional folder. An option or a second
// folder is refused with exit 2 before the study starts (it used to take
// --help for the folder to write into and run the whole study there).
TEST(ReproduceCommandLine, RefusesAnOptionOrASecondFolderBeforeRunningAnything) {
  const std::filesystem::path tool = std::filesystem::path(SEABED_BINARY_ROOT) / "tools/seabed_reproduce";
  ASSERT_TRUE(std::filesystem::exists(tool)) << tool << " not found: build seabed_reproduce";
  testing::ToolExit e = testing::run_tool(tool, "--colour");
  EXPECT_EQ(e.status, 2) << e.out;
  EXPECT_NE(e.out.find("--colour"), std::string::npos) << e.out;
  e = testing::run_tool(tool, "first second");
  EXPECT_EQ(e.status, 2) << e.out;
  EXPECT_NE(e.out.find("second"), std::string::npos) << e.out;
  e = testing::run_tool(tool, "--help");
  EXPECT_EQ(e.status, 0) << e.out;
  EXPECT_NE(e.out.find("DOCS_DIR"), std::string::npos) << e.out;
  EXPECT_EQ(e.out.find("wrote"), std::string::npos) << e.out;
}

}  // namespace
}  // namespace seabed::reproduction
