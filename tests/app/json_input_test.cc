// JSON from the user nested past the depth limit or with a repeated key
// (description/json_input.h): refused with exit 2, the file and the field
// named, by the built CLI (validate, run, --set values), never a crash.
// Before the limit, 60,000 levels of brackets crashed the process (SIGSEGV).
// The sweep file's cases are in sweep_test.cc.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/scenario_loader.h"
#include "description/input_error.h"
#include "description/json_input.h"
#include "tests/app/cli_runner.h"
#include "tests/support/test_folder.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;

const fs::path kRoot = SEABED_SOURCE_ROOT;
const fs::path kMinimal = kRoot / "tests/data/scenarios/minimal.json";

// `levels` arrays inside one another.
std::string nested(std::size_t levels) { return std::string(levels, '[') + std::string(levels, ']'); }

// The minimal scenario (tests/data/scenarios/minimal.json) with `name` set to `name_value`.
std::string minimal_named(const std::string& name_value) {
  return R"({"name": )" + name_value + R"(, "duration_s": 2,
  "trajectory": {"start_q_deg": [0, 30, 60, 90], "waypoints": [{"q_deg": [0, 40, 60, 80]}]}})";
}

std::string load_error(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scenario(text, kRoot / "tests/data/scenarios/inline.json", overrides);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

// The deepest text still accepted: kMaxJsonDepth containers, the outer object one of them.
TEST(JsonInput, RefusesASubnormalNumberNamingItsPointerAndKeepsZeroAndTheSmallestNormal) {
  try {
    parse_json_input<nlohmann::json>(R"({"a": [1, {"b": 1e-320}]})");
    FAIL() << "parsed a subnormal number";
  } catch (const JsonInputError& error) {
    EXPECT_EQ(error.kind(), JsonInputError::Kind::kSubnormal);
    EXPECT_EQ(error.field(), "/a/1/b");
    EXPECT_NE(error.problem().find("subnormal"), std::string::npos) << error.problem();
  }
  EXPECT_NO_THROW(parse_json_input<nlohmann::json>(R"([0, 0.0, -0.0, 2.2250738585072014e-308, -1e-300])"));
}

TEST(ScenarioLoader, AcceptsSixtyFourLevelsOfNestingAndRefusesSixtyFiveNamingThePointer) {
  const std::string at_limit = load_error(minimal_named(nested(kMaxJsonDepth - 1)));
  EXPECT_EQ(at_limit.find("nested deeper"), std::string::npos) << at_limit;
  EXPECT_NE(at_limit.find("/name: expected"), std::string::npos) << at_limit;  // parsed, then checked
  const std::string past = load_error(minimal_named(nested(kMaxJsonDepth)));
  std::string pointer = "/name";
  for (int i = 0; i < kMaxJsonDepth - 1; ++i) pointer += "/0";
  EXPECT_NE(past.find(": " + pointer + ": nested deeper than 64 objects and arrays (at line 1, column 73)"),
            std::string::npos)
      << past;
}

TEST(ScenarioLoader, NamesTheLineOfTheBracketPastTheLimitAfterCommentsAndStrings) {
  // Brackets in strings and comments do not count.
  const std::string text = "// [[[[\n" + minimal_named("[\"[[[[\", /* [[[ */\n" + nested(70) + "]");
  const std::string message = load_error(text);
  EXPECT_NE(message.find("nested deeper than 64 objects and arrays (at line 3, column 63)"), std::string::npos)
      << message;
}

// A folder of its own for each test, removed afterwards.
class DeepInput : public testing::TestFolder {
 protected:
  DeepInput() : TestFolder("seabed_deep_") {}

  testing::CliResult seabed(const std::vector<std::string>& args) {
    testing::CliOptions options;
    options.cwd = dir_;
    return testing::run_seabed(args, options);
  }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path file = dir_ / name;
    std::ofstream(file) << text;
    return file;
  }
};

TEST_F(DeepInput, ValidateCommandRefusesAScenarioNestedAHundredThousandLevelsNamingTheField) {
  const fs::path file = write("deep.json", minimal_named(nested(100000)));
  const testing::CliResult r = seabed({"validate", file.string()});
  EXPECT_EQ(r.signal, 0) << "crashed: " << r.err.substr(0, 400);
  EXPECT_EQ(r.exit_code, 2) << r.err.substr(0, 400);
  EXPECT_EQ(r.err.rfind(file.string() + ": /name/0/0/", 0), 0u) << r.err.substr(0, 400);
  EXPECT_NE(r.err.find("nested deeper than 64 objects and arrays (at line 1, column 73)"), std::string::npos)
      << r.err.substr(0, 400);
  EXPECT_LT(r.err.size(), 1000u);  // not the input echoed back
  EXPECT_EQ(r.out, "");
}

TEST_F(DeepInput, RunCommandRefusesADeepScenarioWithExitTwoAndWritesNothing) {
  const fs::path file = write("deep.json", minimal_named(nested(100000)));
  const testing::CliResult r = seabed({"run", file.string(), "--out", (dir_ / "out").string()});
  EXPECT_EQ(r.signal, 0) << "crashed: " << r.err.substr(0, 400);
  EXPECT_EQ(r.exit_code, 2) << r.err.substr(0, 400);
  EXPECT_NE(r.err.find("nested deeper than 64"), std::string::npos) << r.err.substr(0, 400);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(DeepInput, ValidateCommandStillReadsAScenarioNestedFiftyLevels) {
  // Fifty levels parse: the error is the ordinary one, that a name is a string.
  const fs::path file = write("fifty.json", minimal_named(nested(50)));
  const testing::CliResult r = seabed({"validate", file.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind(file.string() + ": /name: expected", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find("nested deeper"), std::string::npos) << r.err;
  EXPECT_EQ(seabed({"validate", write("ok.json", minimal_named("\"ok\"")).string()}).exit_code, 0);
}

TEST_F(DeepInput, ValidateCommandRefusesADeepSetValueNamingTheOverride) {
  // 60,000 levels (120 kB) fit in one argument (at most 128 KiB on Linux).
  const testing::CliResult r = seabed({"validate", kMinimal.string(), "--set", "name=" + nested(60000)});
  EXPECT_EQ(r.signal, 0) << "crashed: " << r.err.substr(0, 400);
  EXPECT_EQ(r.exit_code, 2) << r.err.substr(0, 400);
  EXPECT_EQ(r.err.rfind(kMinimal.string() + ": --set name=[[[[", 0), 0u) << r.err.substr(0, 400);
  EXPECT_NE(r.err.find("...: the value at /0/0/0/"), std::string::npos) << r.err.substr(0, 400);
  EXPECT_NE(r.err.find("nested deeper than 64 objects and arrays"), std::string::npos) << r.err.substr(0, 400);
  EXPECT_LT(r.err.size(), 1000u);
  // Fifty levels: parsed, then refused for what they are.
  const testing::CliResult fifty = seabed({"validate", kMinimal.string(), "--set", "name=" + nested(50)});
  EXPECT_EQ(fifty.exit_code, 2);
  EXPECT_EQ(fifty.err.rfind(kMinimal.string() + ": /name: expected", 0), 0u) << fifty.err;
}

TEST_F(DeepInput, ValidateCommandRefusesARepeatedKeyInASetValue) {
  const std::string set = R"(physics={"substeps": 4, "substeps": 8})";
  const testing::CliResult r = seabed({"validate", kMinimal.string(), "--set", set});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind(kMinimal.string() + ": --set " + set +
                            ": the value at /substeps: duplicate key \"substeps\" (each key may appear once)",
                        0),
            0u)
      << r.err;
  // Once is fine.
  EXPECT_EQ(seabed({"validate", kMinimal.string(), "--set", R"(physics={"substeps": 8})"}).exit_code, 0);
}

TEST(DescribeJson, QuotesAValueByItsKindAndCutsItAtSixtyCharacters) {
  EXPECT_EQ(describe_json(nlohmann::json("x")), "the string \"x\"");
  EXPECT_EQ(describe_json(nlohmann::ordered_json::array({1, 2})), "an array [1,2]");
  EXPECT_EQ(describe_json(nlohmann::json::object({{"a", 1}})), "an object {\"a\":1}");
  EXPECT_EQ(describe_json(nlohmann::json(2.5)), "2.5");
  EXPECT_EQ(describe_json(nlohmann::json(nullptr)), "null");
  EXPECT_EQ(describe_json(nlohmann::json(true)), "true");
  const std::string long_text = describe_json(nlohmann::json(std::string(100, 'a')));
  EXPECT_EQ(long_text, "the string \"" + std::string(56, 'a') + "...");
}

}  // namespace
}  // namespace seabed
