// The sweep's CSV (app/sweep_csv.cc): quoting that reads back, the columns of
// a row by name, a run that could not be run, and the reading of a file that
// a write cut short or that holds lines that are not rows.

#include <gtest/gtest.h>

#include <fstream>

#include "app/sweep.h"
#include "app/sweep_internal.h"
#include "support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;
using namespace sweep_detail;
using nlohmann::json;

SweepSpec two_runs() {
  SweepSpec spec;
  spec.parameters = {"control.contact_threshold_N", "control.detector.kind"};
  spec.values = {{json(5), json("cartesian")}, {json(7.5), json("joint")}};
  return spec;
}

TEST(SweepCsv, FieldsWithCommasQuotesAndNewlinesReadBack) {
  const std::vector<std::string> fields = {"plain", "a,b", "say \"hi\"", "", "x"};
  const std::string line = csv_line(fields);
  EXPECT_EQ(line, "plain,\"a,b\",\"say \"\"hi\"\"\",,x\n");
  EXPECT_EQ(parse_csv_line(line.substr(0, line.size() - 1)), fields);
  // A newline inside a field becomes a space: one row stays one line.
  EXPECT_EQ(csv_line({"a\nb"}), "\"a b\"\n");
}

TEST(SweepCsv, TheHeaderIsRunTheParametersAndTheMetricColumns) {
  const std::vector<std::string> h = csv_header(two_runs());
  ASSERT_EQ(h.size(), 3 + std::size(kMetricColumns));
  EXPECT_EQ(h[0], "run");
  EXPECT_EQ(h[1], "control.contact_threshold_N");
  EXPECT_EQ(h[3 + metric_column("verdict")], "verdict");
  EXPECT_EQ(h[3 + metric_column("iso_verdict")], "iso_verdict");
  EXPECT_EQ(h.back(), "wall_time_s");
}

TEST(SweepCsv, ARowHasEachMetricInItsNamedColumn) {
  Metrics m;
  m.cartesian_error_max_m = 0.25;
  m.sim_time_s = 2.0;
  m.wall_time_s = 1.23456;
  m.pass = false;
  m.failed_expectations = {"a < 1", "b > 2"};
  const std::vector<std::string> r = row_of(two_runs(), 1, &m, "");
  ASSERT_EQ(r.size(), csv_header(two_runs()).size());
  EXPECT_EQ(r[0], "1");
  EXPECT_EQ(r[1], "7.5");
  EXPECT_EQ(r[2], "joint");  // a string value without its JSON quotes
  EXPECT_EQ(metric_field(r, metric_column("cartesian_error_max_m")), "0.25");
  EXPECT_EQ(metric_field(r, metric_column("sim_time_s")), "2.0");
  EXPECT_EQ(metric_field(r, metric_column("safety.pass")), "");     // no phantoms
  EXPECT_EQ(metric_field(r, metric_column("iso_verdict")), "none");
  EXPECT_EQ(metric_field(r, metric_column("verdict")), "fail");
  EXPECT_EQ(metric_field(r, metric_column("failed_expectations")), "a < 1; b > 2");
  EXPECT_EQ(metric_field(r, metric_column("wall_time_s")), "1.235");
}

TEST(SweepCsv, ARunThatCouldNotRunHasOnlyItsErrorAndVerdict) {
  const std::vector<std::string> r = row_of(two_runs(), 0, nullptr, "scenario.json: /x: bad");
  ASSERT_EQ(r.size(), csv_header(two_runs()).size());
  for (std::size_t c = 0; c < std::size(kMetricColumns); ++c) {
    const std::string expected = c == metric_column("verdict")               ? "error"
                                 : c == metric_column("failed_expectations") ? "scenario.json: /x: bad"
                                                                             : "";
    EXPECT_EQ(metric_field(r, c), expected) << kMetricColumns[c];
  }
}

class SweepCsvFile : public testing::TestFolder {
 protected:
  SweepCsvFile() : TestFolder("seabed_sweep_csv_") {}
};

TEST_F(SweepCsvFile, ReadsRowsByRunAndDropsLinesThatAreNotRows) {
  const SweepSpec spec = two_runs();
  Metrics m;
  const std::string header = csv_line(csv_header(spec));
  const std::string row1 = csv_line(row_of(spec, 1, &m, "")), row0 = csv_line(row_of(spec, 0, &m, ""));
  const fs::path file = dir_ / "sweep.csv";
  // Rows out of order, a short row, an index that is no number, one too large
  // for any run, and a last line whose write never finished.
  std::ofstream(file) << header << row1 << "1,2\n" << "x" << row0.substr(1) << "99999999999999999999999"
                      << row0.substr(1) << row0 << row1.substr(0, 10);
  const CsvTable t = read_csv(file);
  EXPECT_FALSE(t.clean);
  EXPECT_EQ(t.header, csv_header(spec));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows.begin()->first, 0);
  EXPECT_EQ(table_text(t), header + row0 + row1);  // in run order
  EXPECT_TRUE(foreign_rows(t, spec, nullptr).empty());
}

TEST_F(SweepCsvFile, RowsOfAnotherSweepOrShardAreNamed) {
  const SweepSpec spec = two_runs();
  CsvTable t;
  t.header = csv_header(spec);
  Metrics m;
  t.rows[0] = row_of(spec, 0, &m, "");
  t.rows[5] = row_of(spec, 0, &m, "");
  t.rows[5][0] = "5";
  t.rows[1] = row_of(spec, 1, &m, "");
  t.rows[1][1] = "8";
  const std::vector<std::string> problems = foreign_rows(t, spec, nullptr);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0], "run 1 has control.contact_threshold_N = 8, the sweep 7.5");
  EXPECT_EQ(problems[1], "run 5 is not a run of this sweep (2 runs)");
  const Shard second{1, 2};
  EXPECT_EQ(foreign_rows(t, spec, &second)[0], "run 0 is not of shard 2/2");
}

}  // namespace
}  // namespace seabed
