#include "throwmap/allowed_collision_matrix.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap {
namespace {

const Model& arm() {
  static const Model model = load_model(test::data_dir() / "three_link_arm.urdf");
  return model;
}

int link(const char* name) { return *arm().find_link(name); }

TEST(AllowedCollisionMatrix, AdjacentPairsIncludeFixedJointGroups) {
  const AllowedCollisionMatrix acm = adjacent_acm(arm());
  ASSERT_EQ(acm.size(), static_cast<int>(arm().links.size()));
  EXPECT_EQ(acm.reason(link("base"), link("link1")), AllowReason::kAdjacent);
  EXPECT_EQ(acm.reason(link("link1"), link("link2")), AllowReason::kAdjacent);
  EXPECT_EQ(acm.reason(link("link3"), link("link2")), AllowReason::kAdjacent);  // symmetric
  EXPECT_EQ(acm.reason(link("link3"), link("tool")), AllowReason::kAdjacent);
  // tool is welded to link3, so link3's parent is adjacent to it as well.
  EXPECT_EQ(acm.reason(link("link2"), link("tool")), AllowReason::kAdjacent);
  EXPECT_EQ(acm.reason(link("base"), link("link2")), AllowReason::kNone);
  EXPECT_EQ(acm.reason(link("link1"), link("link3")), AllowReason::kNone);
  EXPECT_EQ(acm.model_hash, arm().hash());
  int adjacent = 0;
  for (const auto& [r, n] : acm.stats())
    if (r == AllowReason::kAdjacent) adjacent = n;
  EXPECT_EQ(adjacent, 5);
}

TEST(AllowedCollisionMatrix, SaveLoadRoundTrip) {
  AllowedCollisionMatrix acm = adjacent_acm(arm());
  acm.set(link("base"), link("link3"), AllowReason::kNever);
  acm.set(link("base"), link("tool"), AllowReason::kUser);
  acm.seed = 7;
  acm.samples = 1234;
  acm.mode = "proxy";
  acm.inflation = 0.05;
  const auto path = std::filesystem::temp_directory_path() / "throwmap_test_acm.json";
  save_acm(acm, arm(), path);
  const AllowedCollisionMatrix back = load_acm(arm(), path, arm().hash());
  ASSERT_EQ(back.size(), acm.size());
  for (int a = 0; a < acm.size(); ++a)
    for (int b = 0; b < acm.size(); ++b) EXPECT_EQ(back.reason(a, b), acm.reason(a, b)) << a << " " << b;
  EXPECT_EQ(back.seed, 7u);
  EXPECT_EQ(back.samples, 1234u);
  EXPECT_EQ(back.mode, "proxy");
  EXPECT_DOUBLE_EQ(back.inflation, 0.05);
  EXPECT_EQ(back.model_hash, arm().hash());
  std::filesystem::remove(path);
}

TEST(AllowedCollisionMatrix, ForeignHashAndUnknownLinksAreRejected) {
  const auto path = std::filesystem::temp_directory_path() / "throwmap_test_acm_bad.json";
  save_acm(adjacent_acm(arm()), arm(), path);
  EXPECT_THROW(load_acm(arm(), path, arm().hash() ^ 1), InputError);
  EXPECT_NO_THROW(load_acm(arm(), path));  // 0 = no hash check
  {
    std::ifstream in(path);
    auto j = nlohmann::json::parse(in);
    j["pairs"].push_back({{"a", "base"}, {"b", "ghost"}, {"reason", "user"}});
    std::ofstream(path) << j.dump();
  }
  EXPECT_THROW(load_acm(arm(), path), InputError);
  std::ofstream(path) << "{not json";
  EXPECT_THROW(load_acm(arm(), path), InputError);
  std::filesystem::remove(path);
  EXPECT_THROW(load_acm(arm(), path), InputError);
}

TEST(AllowedCollisionMatrix, HashHex) {
  EXPECT_EQ(hash_to_hex(0x1234abcdULL), "000000001234abcd");
  EXPECT_EQ(hash_to_hex(~0ULL), "ffffffffffffffff");
}

TEST(AllowedCollisionMatrix, DefaultFileMissingFallsBack) {
  std::string why;
  EXPECT_FALSE(try_load_default_acm(arm(), why).has_value());
  EXPECT_NE(why.find("acm.json"), std::string::npos);
}

}  // namespace
}  // namespace throwmap
