// Shards of a sweep (app/sweep_shard.cc): the numbers of --shard and the batch
// indices, the CSV names and their reading back, the manifest.

#include <gtest/gtest.h>

#include <fstream>

#include "app/sweep.h"
#include "app/sweep_internal.h"
#include "description/input_error.h"
#include "support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;
using namespace sweep_detail;

TEST(SweepShard, ParsePositiveTakesDigitsOnlyAndNamesTheField) {
  EXPECT_EQ(parse_positive("0", "--shard"), 0);
  EXPECT_EQ(parse_positive("999999999", "--shard"), 999999999);
  for (const char* bad : {"", "-1", "+2", "1.5", " 3", "1000000000", "99999999999999999999"}) {
    try {
      parse_positive(bad, "SLURM_ARRAY_TASK_ID");
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()),
                std::string("SLURM_ARRAY_TASK_ID: expected a non-negative integer, got \"") + bad + "\"");
    }
  }
}

TEST(SweepShard, CsvNamesReadBackToTheirShard) {
  EXPECT_EQ(sweep_csv_name({0, 1}), "sweep.csv");
  for (const Shard s : {Shard{0, 4}, Shard{3, 4}, Shard{11, 12}}) {
    const std::optional<Shard> back = shard_of_name(fs::path("out") / sweep_csv_name(s));
    ASSERT_TRUE(back) << sweep_csv_name(s);
    EXPECT_EQ(back->index, s.index);
    EXPECT_EQ(back->count, s.count);
  }
  for (const char* other : {"sweep.csv", "sweep.shard-0-of-4.csv", "sweep.shard-5-of-4.csv", "sweep.shard-1-of-4.csv.bak",
                            "x.shard-1-of-4.csv", "sweep.shard-1234567-of-9999999.csv"})
    EXPECT_FALSE(shard_of_name(other)) << other;
}

TEST(SweepShard, SelectShardFromTheOptionOrABatchIndex) {
  const auto none = [](const char*) -> const char* { return nullptr; };
  const auto slurm = [](const char* name) -> const char* {
    return std::string(name) == "SLURM_ARRAY_TASK_ID" ? "2" : nullptr;
  };
  const Shard a = select_shard("2/4", 0, none);
  EXPECT_EQ(a.index, 1);
  EXPECT_EQ(a.count, 4);
  const Shard b = select_shard("", 0, slurm, 4);  // the count from the manifest
  EXPECT_EQ(b.index, 2);
  EXPECT_EQ(b.count, 4);
  EXPECT_EQ(select_shard("", 0, none).count, 1);
  EXPECT_THROW(select_shard("5/4", 0, none), InputError);
  EXPECT_THROW(select_shard("", 0, slurm), InputError);     // no count
  EXPECT_THROW(select_shard("", 2, slurm), InputError);     // index 2 of 2
}

class SweepManifestFile : public testing::TestFolder {
 protected:
  SweepManifestFile() : TestFolder("seabed_sweep_shard_") {}
};

TEST_F(SweepManifestFile, ReadsBackWhatItWrote) {
  SweepManifest m;
  m.sweep_id = "0123456789abcdef";
  m.runs = 12;
  m.shard_count = 4;
  m.parameters = {"control.contact_threshold_N", "duration_s"};
  m.sweep_file = "sweeps/threshold.json";
  EXPECT_FALSE(read_sweep_manifest(dir_));
  std::ofstream(dir_ / kSweepManifestName) << manifest_text(m);
  const std::optional<SweepManifest> back = read_sweep_manifest(dir_);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->sweep_id, m.sweep_id);
  EXPECT_EQ(back->runs, m.runs);
  EXPECT_EQ(back->shard_count, m.shard_count);
  EXPECT_EQ(back->parameters, m.parameters);
  EXPECT_EQ(back->sweep_file, m.sweep_file);
  EXPECT_NE(manifest_text(m).find("\"format\": \"seabed-sweep-manifest/1\""), std::string::npos);
  std::ofstream(dir_ / kSweepManifestName, std::ios::trunc) << R"({"format": "other"})";
  EXPECT_THROW(read_sweep_manifest(dir_), InputError);
}

}  // namespace
}  // namespace seabed
