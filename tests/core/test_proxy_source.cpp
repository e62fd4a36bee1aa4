// Proxy sources: the Hubo keeps its published proxies under auto; decomposed proxies
// cover the shells (issue 13: >= 98 % of shell vertices, the parent's proxies counted) and
// give a visual-only hand a proxy, whatever the thread count.
#include "throwmap/proxy_source.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <unistd.h>

#include "test_support.hpp"
#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/proxy_coverage.hpp"
#include "throwmap/robot_context.hpp"

namespace throwmap {
namespace {

std::filesystem::path vendor_urdf() { return test::data_dir() / "vendor_humanoid" / "vendor_humanoid.urdf"; }

Model load(const std::filesystem::path& urdf, ProxySource source, int threads = 0) {
  ModelLoadOptions o;
  o.proxies = source;
  o.proxy_threads = threads;
  return load_model(urdf, o);
}

const Model& vendor_decomposed() {
  static const Model m = load(vendor_urdf(), ProxySource::kDecomposed);
  return m;
}
const Model& hubo_decomposed() {
  static const Model m = load(test::hubo_urdf(), ProxySource::kDecomposed);
  return m;
}

const LinkCoverage* find(const CoverageReport& r, const std::string& name) {
  for (const LinkCoverage& c : r.links)
    if (c.name == name) return &c;
  return nullptr;
}

TEST(ProxySource, NamesRoundTripAndBadNamesNameTheField) {
  for (ProxySource s : {ProxySource::kPublished, ProxySource::kDecomposed, ProxySource::kAuto})
    EXPECT_EQ(proxy_source_from_string(to_string(s)), s);
  try {
    proxy_source_from_string("hulls", "--proxies");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--proxies"), std::string::npos) << e.what();
  }
}

TEST(ProxySource, AutoKeepsTheHubosPublishedProxiesAndDecomposesTheVendors) {
  // The Hubo ships an ACM for its URDF's collision elements: auto leaves them as they are.
  EXPECT_EQ(load(test::hubo_urdf(), ProxySource::kAuto).hash(), test::hubo().hash());
  // The vendor's robot ships none: auto is decomposed.
  EXPECT_EQ(load(vendor_urdf(), ProxySource::kAuto).hash(), vendor_decomposed().hash());
  EXPECT_NE(vendor_decomposed().hash(), load_model(vendor_urdf()).hash());
}

TEST(ProxySource, DecomposedProxiesCoverTheShells) {
  for (const Model* m : {&vendor_decomposed(), &hubo_decomposed()}) {
    const CollisionWorld world(*m, CollisionOptions{}, adjacent_acm(*m));
    const CoverageReport r = proxy_coverage(world);
    EXPECT_GE(r.fraction_with_parent(), 0.98) << m->name;
    EXPECT_GE(r.fraction(), 0.98) << m->name;
    for (const LinkCoverage& c : r.links) EXPECT_GE(c.fraction_with_parent(), 0.95) << m->name << " " << c.name;
  }
  // The published Hubo primitives leave much of the shells out (79 % with the parent's).
  const CollisionWorld published(test::hubo(), CollisionOptions{}, adjacent_acm(test::hubo()));
  EXPECT_LT(proxy_coverage(published).fraction_with_parent(), 0.9);
}

TEST(ProxySource, AVisualOnlyHandGetsProxies) {
  const Model& m = vendor_decomposed();
  const CollisionWorld world(m, CollisionOptions{}, adjacent_acm(m));
  const CoverageReport r = proxy_coverage(world);
  const LinkCoverage* hand = find(r, "r_hand");
  ASSERT_NE(hand, nullptr);
  EXPECT_GT(hand->proxies, 0u);
  EXPECT_EQ(hand->inside, hand->vertices);
}

TEST(ProxySource, ThreadCountDoesNotChangeTheProxies) {
  EXPECT_EQ(load(vendor_urdf(), ProxySource::kDecomposed, 1).hash(), vendor_decomposed().hash());
}

TEST(ProxySource, DecomposedPartsAreCachedAndADamagedEntryIsReplaced) {
  const auto dir = std::filesystem::temp_directory_path() / ("throwmap-test-proxy-cache-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  ModelLoadOptions o;
  o.proxies = ProxySource::kDecomposed;
  o.proxy_cache_dir = dir;
  const Model first = load_model(vendor_urdf(), o);  // decomposed, then written
  EXPECT_EQ(first.hash(), vendor_decomposed().hash());
  const auto file = dir / "proxies" / (hash_to_hex(load_model(vendor_urdf()).hash()) + "-decomposed.json");
  ASSERT_TRUE(std::filesystem::exists(file));
  const Model second = load_model(vendor_urdf(), o);  // read back: the same parts, bit for bit
  EXPECT_EQ(second.hash(), first.hash());
  EXPECT_EQ(second.proxies, "decomposed");
  // A damaged entry is decomposed again and replaced.
  { std::ofstream(file, std::ios::trunc) << "{\"key\": 1"; }
  EXPECT_EQ(load_model(vendor_urdf(), o).hash(), first.hash());
  EXPECT_GT(std::filesystem::file_size(file), 100u);
  // Other decomposition options are another key: not read from this entry.
  Model m = load_model(vendor_urdf());
  ConvexDecompositionOptions coarse;
  coarse.concavity = 20;
  apply_proxy_source(m, ProxySource::kDecomposed, 0, coarse, dir);
  Model direct = load_model(vendor_urdf());
  apply_proxy_source(direct, ProxySource::kDecomposed, 0, coarse);
  EXPECT_EQ(m.hash(), direct.hash());
  std::filesystem::remove_all(dir);
}

TEST(ProxySource, TheDecomposedRestPoseIsFreeInBothModes) {
  for (const Model* m : {&vendor_decomposed(), &hubo_decomposed()}) {
    ProfileOptions o;
    o.acm_samples = 2000;  // the test asks for a free rest pose, not the shipped sample count
    o.cache_dir = std::filesystem::temp_directory_path() / ("throwmap-test-proxy-source-" + std::to_string(::getpid()));
    const RobotContext c(*m, "", o);
    for (CollisionMode mode : {CollisionMode::kProxy, CollisionMode::kMesh}) {
      CollisionOptions co;
      co.mode = mode;
      const CollisionWorld world(c.model(), co, c.acm(mode).acm);
      CollisionScratch scratch(world);
      const auto check = world.check(c.profile().rest, scratch);
      EXPECT_TRUE(check.free) << m->name << " " << to_string(mode) << ": "
                              << (check.contacts.empty() ? "" : c.model().links.at(static_cast<std::size_t>(check.contacts[0].link_a)).name + "-" +
                                                                    c.model().links.at(static_cast<std::size_t>(check.contacts[0].link_b)).name);
    }
    std::filesystem::remove_all(o.cache_dir);
  }
}

}  // namespace
}  // namespace throwmap
