#include "app/metrics.h"

#include <gtest/gtest.h>

namespace seabed {
namespace {

Expectation expect(const std::string& metric, const std::string& op, double value) {
  return {metric, op, value, metric + " " + comparison_symbol(op) + " " + std::to_string(value)};
}

TEST(Expectations, CompareABooleanMetricAsOneOrZero) {
  Metrics m;
  PhantomContact hand;
  hand.body_region = "hand";
  hand.pass = true;
  PhantomContact head;
  head.body_region = "skull_forehead";
  head.pass = false;
  m.safety = {hand, head};
  const auto results = evaluate_expectations(
      {expect("safety.0.pass", "ge", 1), expect("safety.1.pass", "ge", 1)}, m.to_json());
  ASSERT_EQ(results.size(), 2u);
  EXPECT_TRUE(results[0].found);
  EXPECT_EQ(results[0].measured, 1.0);
  EXPECT_TRUE(results[0].pass);
  EXPECT_TRUE(results[1].found);
  EXPECT_EQ(results[1].measured, 0.0);
  EXPECT_FALSE(results[1].pass);
}

TEST(Expectations, ReachSafetyAndDetectionFiguresByTheirPaths) {
  Metrics m;
  PhantomContact c;
  c.peak_force_N = 47.0;
  m.safety = {c};
  m.detection.detection_delay_s = 0.007;
  check_expectations({expect("safety.0.peak_force_N", "lt", 140),
                      expect("detection.detection_delay_s", "le", 0.005)},
                     &m);
  EXPECT_FALSE(m.pass);
  ASSERT_EQ(m.failed_expectations.size(), 1u);
  EXPECT_NE(m.failed_expectations[0].find("detection.detection_delay_s"), std::string::npos);
}

}  // namespace
}  // namespace seabed
