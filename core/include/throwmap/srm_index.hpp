// Spatial index over SRM points: nearest sample, and "is every point of this list
// within distance d of some sample" (the paper's test for a throwing line L_d, run
// thousands of times per plan). Two interchangeable back ends, measured in
// bench/bench_srm.cpp: a kd-tree (nanoflann) and a uniform voxel hash.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "throwmap/model.hpp"
#include "throwmap/sparse_reachable_map.hpp"

namespace throwmap {

enum class SrmIndexKind { kKdTree, kVoxelHash };
const char* to_string(SrmIndexKind kind);

struct SrmNeighbor {
  std::uint32_t index = 0;  // sample index in the map
  double distance = 0.0;    // [m]
};

class SrmIndex {
 public:
  // Indexes `points` (3 floats per point); the array must outlive the index and not
  // change. voxel_size [m] is the voxel hash's cell edge (<= 0: chosen for about 8
  // points per occupied cell); the kd-tree ignores it.
  SrmIndex(const float* points, std::size_t count, SrmIndexKind kind, double voxel_size = 0.0);
  SrmIndex(const SparseReachableMap& map, SrmIndexKind kind, double voxel_size = 0.0);
  ~SrmIndex();
  SrmIndex(SrmIndex&&) noexcept;
  SrmIndex& operator=(SrmIndex&&) noexcept;

  SrmIndexKind kind() const;
  std::size_t size() const;
  // Heap bytes of the index itself (not the points).
  std::size_t memory_bytes() const;

  // Closest sample (ties: the lower index is not guaranteed); nullopt when empty.
  std::optional<SrmNeighbor> nearest(const Vec3& p) const;
  // Some sample at distance <= d from p.
  bool any_within(const Vec3& p, double d) const;
  bool all_within(std::span<const Vec3> points, double d) const;
  // Index into `points` of the first point with no sample within d; nullopt if none.
  std::optional<std::size_t> first_outside(std::span<const Vec3> points, double d) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace throwmap
