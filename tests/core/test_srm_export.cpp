#include "throwmap/srm_export.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

#include "srm_test_arm.hpp"
#include "throwmap/error.hpp"

namespace throwmap {
namespace {

const SparseReachableMap& map() {
  static const SparseReachableMap m = [] {
    SrmBuildOptions o;
    o.threads = 2;
    return build_srm(test::srm_arm().world, test::srm_arm_request(6000, 2), o);
  }();
  return m;
}

TEST(SrmExport, ManipulabilityMatchesADirectComputation) {
  const auto& arm = test::srm_arm();
  const auto values = srm_measure(arm.model, map(), SrmColor::kManipulability, 2);
  ASSERT_EQ(values.size(), map().size());
  const SrmBinding b = bind_srm(arm.model, map().header);
  KinematicsData data(arm.model);
  for (std::size_t i = 0; i < map().size(); i += 101) {
    forward_kinematics(arm.model, srm_configuration(b, map().joints(i)), data);
    const auto J = point_jacobian(arm.model, b.chain, data);  // all 3 chain joints are active
    const double m = std::sqrt(std::max(0.0, (J * J.transpose()).determinant()));
    ASSERT_NEAR(values[i], m, 1e-6 + 1e-5 * m) << i;
    ASSERT_GE(values[i], 0.0f);
  }
  // Deterministic whatever the thread count.
  EXPECT_EQ(srm_measure(arm.model, map(), SrmColor::kManipulability, 1), values);
}

TEST(SrmExport, JointMarginIsInUnitRange) {
  const auto values = srm_measure(test::srm_arm().model, map(), SrmColor::kJointMargin);
  float lo = 1, hi = 0;
  for (float v : values) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_GE(lo, 0.0f);
  EXPECT_LE(hi, 1.0f);
  EXPECT_GT(hi, 0.5f);
  EXPECT_LT(lo, 0.1f);
  EXPECT_EQ(srm_color_from_string("joint_margin"), SrmColor::kJointMargin);
  EXPECT_THROW(srm_color_from_string("rainbow"), InputError);
}

TEST(SrmExport, PlyHasOneVertexPerSample) {
  const auto values = srm_measure(test::srm_arm().model, map(), SrmColor::kJointMargin);
  const std::string ply = srm_ply(map(), values);
  const std::string marker = "end_header\n";
  const auto end = ply.find(marker);
  ASSERT_NE(end, std::string::npos);
  EXPECT_NE(ply.find("element vertex " + std::to_string(map().size()) + "\n"), std::string::npos);
  EXPECT_EQ(ply.size() - end - marker.size(), map().size() * 19);
  float x;
  std::memcpy(&x, ply.data() + end + marker.size(), 4);
  EXPECT_EQ(x, map().p_BE[0]);
  EXPECT_THROW(srm_ply(map(), {}), InputError);
}

TEST(SrmExport, CsvRoundTripsThePoints) {
  const std::string csv = srm_csv(map());
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x,y,z,r1,r2,r3");
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    if (rows == 7) {
      float v[6];
      ASSERT_EQ(std::sscanf(line.c_str(), "%f,%f,%f,%f,%f,%f", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]), 6);
      EXPECT_EQ(v[0], map().p_BE[21]);
      EXPECT_EQ(v[4], map().joints(7)[1]);
    }
    ++rows;
  }
  EXPECT_EQ(rows, map().size());
  const std::vector<std::uint32_t> some = {3, 5};
  const std::string part = srm_csv(map(), &some);
  EXPECT_EQ(std::count(part.begin(), part.end(), '\n'), 3);
}

TEST(SrmExport, SummaryJsonCarriesCountsExtentsAndHeader) {
  const auto j = nlohmann::json::parse(srm_summary_json(map()));
  EXPECT_EQ(j["counts"]["kept"], map().size());
  EXPECT_EQ(j["counts"]["tried"], 6000);
  EXPECT_EQ(j["counts"]["rejected_collision"], map().rejected_collision);
  EXPECT_EQ(j["header"]["chain"]["tip"], "r_grasp");
  EXPECT_EQ(j["header"]["mode"], "proxy");
  EXPECT_EQ(j["header"]["active"].size(), 3u);
  EXPECT_EQ(j["header"]["static"]["l1"], 0.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(j["extents"]["min"][k].get<double>(), j["mean"][k].get<double>());
    EXPECT_GE(j["extents"]["max"][k].get<double>(), j["mean"][k].get<double>());
  }
  const auto idx = srm_slice(map(), 1, -0.2, -0.12);
  const auto s = nlohmann::json::parse(srm_slice_json(map(), 1, -0.2, -0.12, idx));
  EXPECT_EQ(s["axis"], "y");
  EXPECT_EQ(s["count"], idx.size());
  EXPECT_EQ(s["points"].size(), idx.size());
}

}  // namespace
}  // namespace throwmap
