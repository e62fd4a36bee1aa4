// Actuator limits: the URDF values, the shipped sidecar, overrides and bad files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap {
namespace {

const char* kTwoJoints = R"(<robot name="two">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="3" effort="20"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="4" effort="10"/></joint></robot>)";

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

TEST(ActuatorLimits, SidecarOverlaysTheUrdf) {
  const Model m = load_model_from_string(kTwoJoints, ".");
  const ActuatorLimits u = urdf_actuator_limits(m);
  EXPECT_EQ(u.max_velocity[*m.find_q("j1")], 3.0);
  EXPECT_EQ(u.max_torque[*m.find_q("j2")], 10.0);
  EXPECT_EQ(u.caps.max_acceleration[*m.find_q("j1")], 0.0);  // unknown
  const auto path = write_temp("throwmap_test_actuators.json",
                               R"({"joints": {"j1": {"max_acceleration_rad_s2": 12.5, "reduction": 100},
                                   "hip_yaw": {"max_torque_Nm": 71}, "note": "text is ignored"}})");
  const ActuatorLimits a = load_actuator_limits(m, path);
  const int j1 = *m.find_q("j1"), j2 = *m.find_q("j2");
  EXPECT_EQ(a.caps.max_acceleration[j1], 12.5);
  EXPECT_EQ(a.reduction[j1], 100.0);
  EXPECT_EQ(a.max_velocity[j1], 3.0);  // from the URDF
  EXPECT_EQ(a.source[static_cast<std::size_t>(j1)], "urdf+actuators.json");
  EXPECT_EQ(a.source[static_cast<std::size_t>(j2)], "urdf");  // the sidecar lacks j2
  EXPECT_EQ(a.caps.max_acceleration[j2], 0.0);
  ASSERT_EQ(a.unmatched.size(), 1u);
  EXPECT_EQ(a.unmatched[0], "hip_yaw");
}

TEST(ActuatorLimits, BadFilesAreInputErrors) {
  const Model m = load_model_from_string(kTwoJoints, ".");
  EXPECT_THROW(load_actuator_limits(m, "/nonexistent/actuators.json"), InputError);
  EXPECT_THROW(load_actuator_limits(m, write_temp("throwmap_test_bad1.json", "{not json")), InputError);
  EXPECT_THROW(load_actuator_limits(m, write_temp("throwmap_test_bad2.json", R"({"joints": {"j1": {"max_torque_Nm": -1}}})")),
               InputError);
  EXPECT_THROW(load_actuator_limits(m, write_temp("throwmap_test_bad3.json", R"({"joints": {"j1": {"max_torque_Nm": "a"}}})")),
               InputError);
}

TEST(ActuatorLimits, ShippedHuboSidecar) {
  ASSERT_TRUE(std::filesystem::exists(test::hubo_urdf())) << "the committed Hubo URDF is missing";
  const Model m = load_model(test::hubo_urdf());
  const ActuatorLimits a = default_actuator_limits(m);
  ASSERT_EQ(a.size(), m.nq());
  const int rsp = *m.find_q("RSP");
  EXPECT_NEAR(a.caps.max_acceleration[rsp], 12.38, 1e-12);  // the facts' RSP values
  EXPECT_NEAR(a.max_velocity[rsp], 6.48, 1e-12);
  EXPECT_NEAR(a.max_torque[rsp], 35.0, 1e-12);
  EXPECT_NEAR(a.reduction[rsp], 145.45, 1e-12);
  for (const char* j : {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"}) EXPECT_GT(a.caps.max_acceleration[*m.find_q(j)], 0) << j;
}

}  // namespace
}  // namespace throwmap
