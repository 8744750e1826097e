// Paper section V.A, pick motion with a 10 cm lift: the effect of each model
// error on both controllers (claims 1 and 2 of docs/paper-reproduction.md).
// Contact mode is off: these are tracking claims; what the momentum observer
// makes of the model errors is measured in the last test.

#include <gtest/gtest.h>

#include <cstdio>

#include "scenario_support.h"

namespace seabed {
namespace {

using testing::max_final;
using testing::rms_norm;
using testing::run_scenario;

Metrics pick(const std::string& controller, const std::vector<std::string>& errors) {
  std::vector<std::string> overrides = {"control.controller=\"" + controller + "\"",
                                        "control.contact_mode=false"};
  overrides.insert(overrides.end(), errors.begin(), errors.end());
  Metrics m = run_scenario("pick", overrides).metrics;
  std::printf("%-8s %-40s rms %.4f rad, final %.4f rad, cartesian final %.2f mm\n",
              controller.c_str(), errors.empty() ? "nominal" : errors.front().c_str(), rms_norm(m),
              max_final(m), 1e3 * m.cartesian_error_final_m);
  return m;
}

const std::vector<std::string> kOffset = {"model_errors.motor_offset_deg=2.0"};
const std::vector<std::string> kGravity = {"model_errors.gravity_scale=1.2"};
const std::vector<std::string> kStiffness = {"model_errors.stiffness_scale=1.2"};
const std::vector<std::string> kTransmission = {"model_errors.transmission_scale=1.2"};

TEST(PickReproduction, EveryModelErrorRaisesTheBasicControllersJointError) {
  const double nominal = rms_norm(pick("basic", {}));
  for (const auto& error : {kOffset, kGravity, kStiffness, kTransmission}) {
    // At least 50 % above nominal: each error is a clear effect, not noise.
    EXPECT_GT(rms_norm(pick("basic", error)), 1.5 * nominal) << error.front();
  }
}

TEST(PickReproduction, OffsetGravityAndStiffnessErrorsBarelyChangeTheExtendedController) {
  const double nominal = rms_norm(pick("extended", {}));
  for (const auto& error : {kOffset, kGravity, kStiffness}) {
    const Metrics m = pick("extended", error);
    EXPECT_LT(rms_norm(m), 1.10 * nominal) << error.front();  // the paper's < 10 %
    // No static error: the tool ends within 2 mm of the target (the basic
    // controller ends 24 mm off with the offset error).
    EXPECT_LT(m.cartesian_error_final_m, 0.002) << error.front();
  }
}

TEST(PickReproduction, TransmissionErrorPeakDecaysFasterWithTheExtendedController) {
  const Metrics basic = pick("basic", kTransmission);
  const Metrics extended = pick("extended", kTransmission);
  // Both see the peak (the reflected motor positions are 20 % off)...
  EXPECT_GT(extended.cartesian_error_max_m, 0.02);
  // ...the extended controller removes it by the end, the basic one does not.
  EXPECT_LT(extended.cartesian_error_final_m, 0.005);
  EXPECT_GT(basic.cartesian_error_final_m, 10.0 * extended.cartesian_error_final_m);
  EXPECT_LT(rms_norm(extended), 0.5 * rms_norm(basic));
}

TEST(PickReproduction, ExtendedControllerStaysInABandOverTheRobustnessRanges) {
  // Offset in [-20, 20] deg, gravity and stiffness scale in [0.5, 2]: the RMS
  // error stays within 0.8x to 1.5x nominal and the tool ends within 5 mm.
  // (The paper reports "no change"; here the largest offsets and the stiffest
  // model cost up to 36 %; see docs/paper-reproduction.md.)
  const double nominal = rms_norm(pick("extended", {}));
  const std::vector<std::string> grid = {
      "model_errors.motor_offset_deg=-20", "model_errors.motor_offset_deg=-10",
      "model_errors.motor_offset_deg=10",  "model_errors.motor_offset_deg=20",
      "model_errors.gravity_scale=0.5",    "model_errors.gravity_scale=2.0",
      "model_errors.stiffness_scale=0.5",  "model_errors.stiffness_scale=2.0"};
  for (const std::string& error : grid) {
    const Metrics m = pick("extended", {error});
    EXPECT_GT(rms_norm(m), 0.8 * nominal) << error;
    EXPECT_LT(rms_norm(m), 1.5 * nominal) << error;
    EXPECT_LT(m.cartesian_error_final_m, 0.005) << error;
  }
}

TEST(PickReproduction, MomentumObserverReadsModelErrorsAsAnExternalForceInFreeMotion) {
  // The observer uses the model's gravity and the elastic torque estimate: a
  // wrong model shows up as a force at the tool although nothing touches the
  // arm. Nominal: a few newtons of dynamics; gravity x2 or a 20 % transmission
  // error: more than the 10 N default threshold, which would trigger contact
  // mode in free motion. Figures in docs/paper-reproduction.md.
  const double nominal = pick("extended", {}).contact.max_estimated_force_N;
  EXPECT_LT(nominal, 6.0);
  EXPECT_GT(pick("extended", {"model_errors.gravity_scale=2.0"}).contact.max_estimated_force_N, 10.0);
  EXPECT_GT(pick("extended", kTransmission).contact.max_estimated_force_N, 10.0);
}

}  // namespace
}  // namespace seabed
