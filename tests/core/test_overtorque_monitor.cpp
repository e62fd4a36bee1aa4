// The over-torque shutdown rule on scripted torque traces: below / above the threshold,
// a burst of exactly the window, one sample more, gaps that reset the timer, joints
// without a rule, and bad parameters.
#include <gtest/gtest.h>

#include "throwmap/error.hpp"
#include "throwmap/overtorque_monitor.hpp"

namespace throwmap {
namespace {

constexpr double kDt = 1e-3;

// Feeds joint 0 the trace (one sample per kDt from t = 0); returns the sample index at
// which the monitor reported the joint off, -1 if never.
int trip_index(OvertorqueMonitor& m, const std::vector<double>& trace) {
  for (std::size_t k = 0; k < trace.size(); ++k)
    if (m.update(0, static_cast<double>(k) * kDt, trace[k])) return static_cast<int>(k);
  return -1;
}

std::vector<double> trace(std::initializer_list<std::pair<int, double>> runs) {
  std::vector<double> t;
  for (const auto& [n, v] : runs) t.insert(t.end(), static_cast<std::size_t>(n), v);
  return t;
}

TEST(OvertorqueMonitor, BelowTheThresholdNeverTrips) {
  OvertorqueMonitor m(VecX::Constant(1, 50.0), 0.02, {"RSP"});
  // At the threshold is not above it.
  EXPECT_EQ(trip_index(m, trace({{500, 49.9}, {500, 50.0}, {500, -50.0}})), -1);
  EXPECT_FALSE(m.any_off());
}

TEST(OvertorqueMonitor, ABurstOfExactlyTheWindowIsToleratedOneSampleMoreTrips) {
  // 20 samples above = held above for exactly 20 ms = the window: tolerated.
  OvertorqueMonitor a(VecX::Constant(1, 50.0), 0.02, {"RSP"});
  EXPECT_EQ(trip_index(a, trace({{10, 0.0}, {20, 60.0}, {50, 0.0}})), -1);
  // 21 samples: at the 21st the demand has been above for the whole window and still is.
  OvertorqueMonitor b(VecX::Constant(1, 50.0), 0.02, {"RSP"});
  EXPECT_EQ(trip_index(b, trace({{10, 0.0}, {21, 60.0}, {50, 0.0}})), 30);
  ASSERT_EQ(b.shutdowns().size(), 1u);
  EXPECT_EQ(b.shutdowns()[0].joint, "RSP");
  EXPECT_NEAR(b.shutdowns()[0].t, 0.030, 1e-12);  // t_s = 10 ms, + the 20 ms window
  EXPECT_EQ(b.shutdowns()[0].demand, 60.0);
  EXPECT_EQ(b.shutdowns()[0].threshold, 50.0);
  // Off stays off, whatever the demand does next.
  EXPECT_TRUE(b.update(0, 1.0, 0.0));
  EXPECT_TRUE(b.off(0));
  EXPECT_EQ(b.shutdowns().size(), 1u);
  // Negative demands count by magnitude.
  OvertorqueMonitor c(VecX::Constant(1, 50.0), 0.02);
  EXPECT_EQ(trip_index(c, trace({{25, -60.0}})), 20);
}

TEST(OvertorqueMonitor, GapsResetTheTimer) {
  // 15 above, 1 below, 15 above, ...: never 21 in a row.
  std::vector<double> t;
  for (int r = 0; r < 10; ++r) {
    t.insert(t.end(), 15, 80.0);
    t.push_back(10.0);
  }
  OvertorqueMonitor m(VecX::Constant(1, 50.0), 0.02);
  EXPECT_EQ(trip_index(m, t), -1);
  // A single sample at the threshold is a gap too; after it the timer starts afresh.
  OvertorqueMonitor n(VecX::Constant(1, 50.0), 0.02);
  EXPECT_EQ(trip_index(n, trace({{20, 80.0}, {1, 50.0}, {21, 80.0}})), 41);
}

TEST(OvertorqueMonitor, JointsAreIndependentAndZeroMeansNoRule) {
  VecX thr(3);
  thr << 50.0, 0.0, 10.0;
  OvertorqueMonitor m(thr, 0.005, {"a", "b", "c"});
  for (int k = 0; k < 100; ++k) {
    const double t = k * kDt;
    m.update(0, t, k < 3 ? 100.0 : 0.0);  // 3 ms above: tolerated
    m.update(1, t, 1e6);                  // no rule
    m.update(2, t, k >= 40 ? -11.0 : 0.0);
  }
  EXPECT_FALSE(m.off(0));
  EXPECT_FALSE(m.off(1));
  EXPECT_TRUE(m.off(2));
  ASSERT_EQ(m.shutdowns().size(), 1u);
  EXPECT_EQ(m.shutdowns()[0].joint, "c");
  EXPECT_NEAR(m.shutdowns()[0].t, 0.045, 1e-12);
}

TEST(OvertorqueMonitor, BadParametersAreInputErrors) {
  EXPECT_THROW(OvertorqueMonitor(VecX::Constant(1, -1.0), 0.02), InputError);
  EXPECT_THROW(OvertorqueMonitor(VecX::Constant(1, 1.0), -0.02), InputError);
  EXPECT_THROW(OvertorqueMonitor(VecX::Constant(1, 1.0), std::numeric_limits<double>::quiet_NaN()), InputError);
}

}  // namespace
}  // namespace throwmap
