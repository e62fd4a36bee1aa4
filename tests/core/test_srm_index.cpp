#include "throwmap/srm_index.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "srm_test_arm.hpp"
#include "throwmap/error.hpp"
#include "throwmap/random.hpp"

namespace throwmap {
namespace {

// Float-exact brute force, the same arithmetic as the index.
struct Brute {
  const std::vector<float>& pts;
  float dist_sq(const Vec3& p, std::size_t i) const {
    const float dx = static_cast<float>(p.x()) - pts[3 * i];
    const float dy = static_cast<float>(p.y()) - pts[3 * i + 1];
    const float dz = static_cast<float>(p.z()) - pts[3 * i + 2];
    return dx * dx + dy * dy + dz * dz;
  }
  double nearest(const Vec3& p) const {
    float best = std::numeric_limits<float>::infinity();
    for (std::size_t i = 0; i < pts.size() / 3; ++i) best = std::min(best, dist_sq(p, i));
    return std::sqrt(static_cast<double>(best));
  }
};

// Clustered cloud with holes: a shell plus a dense blob, like a reachable map.
std::vector<float> make_cloud(std::size_t n, std::uint64_t seed) {
  std::vector<float> pts;
  for (std::size_t i = 0; i < n; ++i) {
    SampleRng rng(seed, i);
    Vec3 p;
    if (i % 3 == 0) {
      p = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized() * (0.3 + 0.02 * rng.uniform01());
    } else {
      p = Vec3(rng.uniform(-0.1, 0.25), rng.uniform(-0.4, -0.1), rng.uniform(-0.2, 0.05));
    }
    for (int k = 0; k < 3; ++k) pts.push_back(static_cast<float>(p[k]));
  }
  return pts;
}

std::vector<Vec3> make_queries(std::size_t n, std::uint64_t seed, double half) {
  std::vector<Vec3> q;
  for (std::size_t i = 0; i < n; ++i) {
    SampleRng rng(seed, i);
    q.emplace_back(rng.uniform(-half, half), rng.uniform(-half, half), rng.uniform(-half, half));
  }
  return q;
}

class SrmIndexTest : public ::testing::TestWithParam<std::pair<SrmIndexKind, double>> {};

TEST_P(SrmIndexTest, NearestAgreesWithBruteForce) {
  const auto pts = make_cloud(20000, 1);
  const SrmIndex index(pts.data(), pts.size() / 3, GetParam().first, GetParam().second);
  EXPECT_EQ(index.size(), pts.size() / 3);
  EXPECT_GT(index.memory_bytes(), 0u);
  const Brute brute{pts};
  auto queries = make_queries(800, 2, 0.6);
  queries.emplace_back(5.0, -3.0, 2.0);  // far outside the cloud
  queries.emplace_back(pts[30], pts[31], pts[32]);  // exactly on a sample
  for (const Vec3& q : queries) {
    const auto nn = index.nearest(q);
    ASSERT_TRUE(nn.has_value());
    ASSERT_NEAR(nn->distance, brute.nearest(q), 1e-7) << q.transpose();
    // The returned index really is at that distance.
    ASSERT_NEAR(std::sqrt(static_cast<double>(brute.dist_sq(q, nn->index))), nn->distance, 1e-7);
  }
  EXPECT_EQ(index.nearest(Vec3(pts[30], pts[31], pts[32]))->distance, 0.0);
}

TEST_P(SrmIndexTest, WithinAgreesWithBruteForce) {
  const auto pts = make_cloud(20000, 3);
  const SrmIndex index(pts.data(), pts.size() / 3, GetParam().first, GetParam().second);
  const Brute brute{pts};
  const auto queries = make_queries(800, 4, 0.6);
  std::size_t yes = 0;
  std::size_t no = 0;
  for (double d : {0.0, 0.005, 0.02, 0.1}) {
    for (const Vec3& q : queries) {
      const double nearest = brute.nearest(q);
      if (std::abs(nearest - d) < 1e-6) continue;  // float rounding at the boundary
      const bool expect = nearest <= d;
      ASSERT_EQ(index.any_within(q, d), expect) << q.transpose() << " d=" << d;
      (expect ? yes : no) += 1;
    }
  }
  EXPECT_GT(yes, 150u);
  EXPECT_GT(no, 200u);
  // A sample is within 0 of itself.
  EXPECT_TRUE(index.any_within(Vec3(pts[0], pts[1], pts[2]), 0.0));
}

TEST_P(SrmIndexTest, BatchQueriesAgreeWithSingleOnes) {
  const auto pts = make_cloud(20000, 5);
  const SrmIndex index(pts.data(), pts.size() / 3, GetParam().first, GetParam().second);
  const double d = 0.02;
  for (std::uint64_t line = 0; line < 200; ++line) {
    // A throwing-line-like list: 20 points 1 cm apart from a random start.
    SampleRng rng(6, line);
    const Vec3 start(rng.uniform(-0.1, 0.25), rng.uniform(-0.4, -0.1), rng.uniform(-0.2, 0.05));
    const Vec3 dir = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
    std::vector<Vec3> list;
    for (int k = 0; k < 20; ++k) list.push_back(start + 0.01 * k * dir);
    std::optional<std::size_t> expect;
    for (std::size_t k = 0; k < list.size() && !expect; ++k)
      if (!index.any_within(list[k], d)) expect = k;
    ASSERT_EQ(index.first_outside(list, d), expect);
    ASSERT_EQ(index.all_within(list, d), !expect.has_value());
  }
  EXPECT_TRUE(index.all_within({}, d));
  EXPECT_THROW(index.any_within(Vec3::Zero(), -1.0), InputError);
  EXPECT_THROW(index.any_within(Vec3::Zero(), NAN), InputError);
}

TEST_P(SrmIndexTest, EmptyAndSinglePoint) {
  const SrmIndex empty(nullptr, 0, GetParam().first, GetParam().second);
  EXPECT_FALSE(empty.nearest(Vec3::Zero()).has_value());
  EXPECT_FALSE(empty.any_within(Vec3::Zero(), 1.0));
  const std::vector<float> one = {0.1f, 0.2f, 0.3f};
  const SrmIndex single(one.data(), 1, GetParam().first, GetParam().second);
  EXPECT_EQ(single.nearest(Vec3(1, 1, 1))->index, 0u);
  EXPECT_NEAR(single.nearest(Vec3(0.1, 0.2, 1.3))->distance, 1.0, 1e-6);
  EXPECT_TRUE(single.any_within(Vec3(0.1, 0.2, 0.35), 0.051));
  EXPECT_FALSE(single.any_within(Vec3(0.1, 0.2, 0.35), 0.049));
}

INSTANTIATE_TEST_SUITE_P(Kinds, SrmIndexTest,
                         ::testing::Values(std::make_pair(SrmIndexKind::kKdTree, 0.0),
                                           std::make_pair(SrmIndexKind::kVoxelHash, 0.0),     // automatic cells
                                           std::make_pair(SrmIndexKind::kVoxelHash, 0.003),   // tiny cells
                                           std::make_pair(SrmIndexKind::kVoxelHash, 0.25)));  // huge cells

TEST(SrmIndex, OverARealMap) {
  SrmBuildOptions o;
  o.threads = 2;
  const SparseReachableMap map = build_srm(test::srm_arm().world, test::srm_arm_request(20000, 9), o);
  const SrmIndex kd(map, SrmIndexKind::kKdTree);
  const SrmIndex vox(map, SrmIndexKind::kVoxelHash);
  EXPECT_EQ(kd.kind(), SrmIndexKind::kKdTree);
  EXPECT_EQ(vox.kind(), SrmIndexKind::kVoxelHash);
  for (const Vec3& q : make_queries(500, 10, 0.5)) {
    const Vec3 p = q + Vec3(0, -0.16, 0.15);
    ASSERT_NEAR(kd.nearest(p)->distance, vox.nearest(p)->distance, 1e-7);
    ASSERT_EQ(kd.any_within(p, 0.01), vox.any_within(p, 0.01));
  }
  // Every stored point is its own nearest sample.
  for (std::size_t i = 0; i < map.size(); i += 97) {
    const Vec3 p = map.point(i).cast<double>();
    ASSERT_EQ(kd.nearest(p)->distance, 0.0);
    ASSERT_EQ(vox.nearest(p)->distance, 0.0);
  }
}

}  // namespace
}  // namespace throwmap
