#include "throwmap/srm_cache.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "srm_test_arm.hpp"
#include "throwmap/error.hpp"
#include "throwmap/srm_file.hpp"

namespace throwmap {
namespace {

namespace fs = std::filesystem;

fs::path cache_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("throwmap_test_srmcache_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

TEST(SrmCache, SameRequestSamplesOnce) {
  const fs::path dir = cache_dir("once");
  const SrmCache cache(dir);  // creates the directory
  EXPECT_TRUE(fs::is_directory(dir));
  const auto& world = test::srm_arm().world;
  const SrmRequest r = test::srm_arm_request(4000, 3);
  bool hit = true;
  const SparseReachableMap first = build_srm_cached(world, r, cache, {}, nullptr, &hit);
  EXPECT_FALSE(hit);
  const fs::path path = cache.path_for(first.header);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_EQ(path.parent_path(), dir);
  const auto stamp = fs::last_write_time(path);
  SrmStats stats;
  const SparseReachableMap second = build_srm_cached(world, r, cache, {}, &stats, &hit);
  EXPECT_TRUE(hit);
  EXPECT_EQ(second, first);
  EXPECT_EQ(stats.kept, first.size());
  EXPECT_EQ(fs::last_write_time(path), stamp);

  SrmRequest other = r;
  other.seed = 4;
  EXPECT_NE(cache.path_for(make_srm_header(world, other)), path);
  EXPECT_FALSE(cache.find(make_srm_header(world, other)).has_value());
  fs::remove_all(dir);
}

TEST(SrmCache, DamagedEntryIsAMissAndGetsRebuilt) {
  const fs::path dir = cache_dir("damaged");
  const SrmCache cache(dir);
  const auto& world = test::srm_arm().world;
  const SrmRequest r = test::srm_arm_request(2000, 5);
  const SrmHeader h = make_srm_header(world, r);
  { std::ofstream(cache.path_for(h), std::ios::binary) << "garbage"; }
  std::string why;
  EXPECT_FALSE(cache.find(h, &why).has_value());
  EXPECT_NE(why.find("not a throwmap SRM file"), std::string::npos) << why;
  bool hit = true;
  const SparseReachableMap map = build_srm_cached(world, r, cache, {}, nullptr, &hit);
  EXPECT_FALSE(hit);
  EXPECT_TRUE(cache.find(h).has_value());
  EXPECT_EQ(load_srm(cache.path_for(h)), map);

  // A file under the right name holding another request (a key collision) is no hit.
  SrmRequest other = r;
  other.seed = 99;
  SrmBuildOptions o;
  save_srm(build_srm(world, other, o), cache.path_for(h));
  EXPECT_FALSE(cache.find(h, &why).has_value());
  EXPECT_NE(why.find("different request"), std::string::npos) << why;
  fs::remove_all(dir);
}

TEST(SrmCache, UncreatableDirectoryIsAnInputError) {
  EXPECT_THROW(SrmCache("/proc/throwmap_cannot_create_this"), InputError);
}

}  // namespace
}  // namespace throwmap
