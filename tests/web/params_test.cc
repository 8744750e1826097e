// The parameter table of docs/protocol.md and the document built from a scenario.
#include "web/params.h"

#include <gtest/gtest.h>

#include "app/scenario_loader.h"

namespace seabed::web {
namespace {

TEST(Params, SortsPathsIntoLiveServerAndReset) {
  EXPECT_EQ(param_kind("control.contact_threshold_N"), ParamKind::kLive);
  EXPECT_EQ(param_kind("control.contact_mode"), ParamKind::kLive);
  EXPECT_EQ(param_kind("control.gains.k_q_Nm_per_rad"), ParamKind::kLive);
  EXPECT_EQ(param_kind("control.gains.k_q_Nm_per_rad.2"), ParamKind::kLive);
  EXPECT_EQ(param_kind("control.gains.integral_zone_m"), ParamKind::kLive);
  EXPECT_EQ(param_kind("server.time_scale"), ParamKind::kServer);
  EXPECT_EQ(param_kind("control.controller"), ParamKind::kReset);
  EXPECT_EQ(param_kind("control.gains.velocity_filter_s"), ParamKind::kReset);
  EXPECT_EQ(param_kind("model_errors.gravity_scale"), ParamKind::kReset);
  EXPECT_EQ(param_kind("trajectory.waypoints.1.duration_s"), ParamKind::kReset);
}

TEST(Params, ReadTheValuesAsTheLoaderAppliedThem) {
  const Scenario s = load_scenario(std::string(SEABED_SOURCE_ROOT) + "/assets/scenarios/table_contact.json",
                                   {override_text("control.gains.k_q_Nm_per_rad", 12),
                                    override_text("control.controller", "basic")});
  const nlohmann::json d = params_document(s, ServerParams{});
  EXPECT_EQ(d["control.gains.k_q_Nm_per_rad"], nlohmann::json({12.0, 12.0, 12.0, 12.0}));
  EXPECT_EQ(d["control.controller"], "basic");
  EXPECT_DOUBLE_EQ(d["control.contact_threshold_N"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(d["server.stream_hz"].get<double>(), 60.0);
  EXPECT_EQ(lookup_param(d, "control.gains.k_q_Nm_per_rad.3"), 12.0);
  EXPECT_TRUE(lookup_param(d, "trajectory.waypoints.1.duration_s").is_null());
  // Indices past any array, or too long for a number: no value, no exception.
  EXPECT_TRUE(lookup_param(d, "control.gains.k_q_Nm_per_rad.4").is_null());
  EXPECT_TRUE(lookup_param(d, "control.gains.k_q_Nm_per_rad.1000000").is_null());
  EXPECT_TRUE(lookup_param(d, "control.gains.k_q_Nm_per_rad.99999999999999999999999").is_null());
}

TEST(Params, WriteOverridesAsTheLoaderReadsThem) {
  EXPECT_EQ(override_text("control.controller", "basic"), "control.controller=\"basic\"");
  EXPECT_EQ(override_text("control.contact_mode", false), "control.contact_mode=false");
  EXPECT_EQ(override_text("control.gains.k_q_Nm_per_rad", {1, 2, 3, 4}), "control.gains.k_q_Nm_per_rad=[1,2,3,4]");
}

}  // namespace
}  // namespace seabed::web
