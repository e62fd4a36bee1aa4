#include "throwmap/srm_index.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "throwmap/error.hpp"

namespace throwmap {

const char* to_string(SrmIndexKind kind) { return kind == SrmIndexKind::kKdTree ? "kdtree" : "voxel"; }

struct SrmIndex::Impl {
  virtual ~Impl() = default;
  virtual SrmIndexKind kind() const = 0;
  virtual std::size_t size() const = 0;
  virtual std::size_t memory_bytes() const = 0;
  virtual std::optional<SrmNeighbor> nearest(const Vec3& p) const = 0;
  virtual bool any_within(const Vec3& p, double d) const = 0;
};

namespace {

// Squared radius for an inclusive "<= d" test in float (nanoflann compares with <).
float inclusive_radius_sq(double d) {
  const auto r = static_cast<float>(d * d);
  return std::nextafter(r, std::numeric_limits<float>::infinity());
}

std::array<float, 3> to_float(const Vec3& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

// ---- kd-tree (nanoflann) ------------------------------------------------------------

struct PointCloud {
  const float* pts = nullptr;
  std::size_t n = 0;
  std::size_t kdtree_get_point_count() const { return n; }
  float kdtree_get_pt(std::uint32_t i, std::size_t dim) const { return pts[3 * static_cast<std::size_t>(i) + dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloud, float, std::uint32_t>,
                                                   PointCloud, 3, std::uint32_t>;

// Stops the search at the first point inside the radius.
struct AnyWithinResult {
  float radius_sq;
  bool found = false;
  bool addPoint(float, std::uint32_t) {
    found = true;
    return false;
  }
  float worstDist() const { return radius_sq; }
  bool full() const { return true; }
};

// Single nearest neighbour (nanoflann's KNNResultSet with capacity 1 trips GCC 12's
// -Warray-bounds in its insertion loop).
struct NearestResult {
  float dist_sq = std::numeric_limits<float>::infinity();
  std::uint32_t index = 0;
  bool addPoint(float d, std::uint32_t i) {
    if (d < dist_sq || (d == dist_sq && i < index)) {
      dist_sq = d;
      index = i;
    }
    return true;
  }
  float worstDist() const { return dist_sq; }
  bool full() const { return true; }
};

class KdTreeImpl final : public SrmIndex::Impl {
 public:
  KdTreeImpl(const float* pts, std::size_t n)
      : cloud_{pts, n}, tree_(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(12)) {}
  SrmIndexKind kind() const override { return SrmIndexKind::kKdTree; }
  std::size_t size() const override { return cloud_.n; }
  std::size_t memory_bytes() const override { return const_cast<KdTree&>(tree_).usedMemory(const_cast<KdTree&>(tree_)); }
  std::optional<SrmNeighbor> nearest(const Vec3& p) const override {
    if (cloud_.n == 0) return std::nullopt;
    const auto q = to_float(p);
    NearestResult result;
    tree_.findNeighbors(result, q.data(), nanoflann::SearchParams(32, 0.0f, false));
    return SrmNeighbor{result.index, std::sqrt(static_cast<double>(result.dist_sq))};
  }
  bool any_within(const Vec3& p, double d) const override {
    if (cloud_.n == 0) return false;
    const auto q = to_float(p);
    AnyWithinResult result{inclusive_radius_sq(d)};
    tree_.findNeighbors(result, q.data(), nanoflann::SearchParams(32, 0.0f, false));
    return result.found;
  }

 private:
  PointCloud cloud_;
  KdTree tree_;
};

// ---- voxel hash ------------------------------------------------------------------------
// Points are copied into cell order (contiguous per cell, so a cell scan is one linear
// read); occupied cells sit in an open-addressing table keyed by packed cell coordinates.

class VoxelImpl final : public SrmIndex::Impl {
 public:
  VoxelImpl(const float* pts, std::size_t n, double voxel_size) : n_(n) {
    if (n == 0) return;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], static_cast<double>(pts[3 * i + static_cast<std::size_t>(k)]));
        hi[k] = std::max(hi[k], static_cast<double>(pts[3 * i + static_cast<std::size_t>(k)]));
      }
    origin_ = lo;
    const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-6);
    const bool automatic = !(voxel_size > 0);
    double h = automatic ? std::cbrt(extent.prod() * 8.0 / static_cast<double>(n)) : voxel_size;
    build(pts, h);
    if (automatic) {
      // The bounding box is not full of points: correct once for the occupied fraction.
      const double per_cell = static_cast<double>(n) / static_cast<double>(cells_);
      if (per_cell < 4.0 || per_cell > 16.0) build(pts, h * std::cbrt(8.0 / per_cell));
    }
  }
  SrmIndexKind kind() const override { return SrmIndexKind::kVoxelHash; }
  std::size_t size() const override { return n_; }
  std::size_t memory_bytes() const override {
    return sorted_.capacity() * sizeof(float) + ids_.capacity() * sizeof(std::uint32_t) + table_.capacity() * sizeof(Slot);
  }

  std::optional<SrmNeighbor> nearest(const Vec3& p) const override {
    if (n_ == 0) return std::nullopt;
    const auto q = to_float(p);
    std::array<std::int64_t, 3> c{};
    std::int64_t r0 = 0;  // Chebyshev distance (in cells) from the query cell to the grid
    for (int k = 0; k < 3; ++k) {
      c[k] = cell_coord(p[k], k);
      r0 = std::max({r0, -c[k], c[k] - (dims_[k] - 1)});
    }
    float best = std::numeric_limits<float>::infinity();
    std::uint32_t best_id = 0;
    const std::int64_t max_ring = r0 + std::max({dims_[0], dims_[1], dims_[2]});
    for (std::int64_t r = r0; r <= max_ring; ++r) {
      for_ring(c, r, [&](std::int64_t ix, std::int64_t iy, std::int64_t iz) {
        const Slot* s = find(key(ix, iy, iz));
        if (s == nullptr) return;
        for (std::uint32_t i = s->start, e = s->start + s->count; i < e; ++i) {
          const float d = dist_sq(q, i);
          if (d < best || (d == best && ids_[i] < best_id)) {
            best = d;
            best_id = ids_[i];
          }
        }
      });
      // Every cell of ring r+1 and beyond lies at least r*h from the query.
      const double bound = static_cast<double>(r) * h_;
      if (std::isfinite(best) && static_cast<double>(best) <= bound * bound) break;
    }
    return SrmNeighbor{best_id, std::sqrt(static_cast<double>(best))};
  }

  bool any_within(const Vec3& p, double d) const override {
    if (n_ == 0) return false;
    const auto q = to_float(p);
    const float r2 = inclusive_radius_sq(d);
    std::array<std::int64_t, 3> a{};
    std::array<std::int64_t, 3> b{};
    for (int k = 0; k < 3; ++k) {
      a[k] = std::max<std::int64_t>(cell_coord(p[k] - d, k), 0);
      b[k] = std::min<std::int64_t>(cell_coord(p[k] + d, k), dims_[k] - 1);
      if (a[k] > b[k]) return false;
    }
    for (std::int64_t iz = a[2]; iz <= b[2]; ++iz)
      for (std::int64_t iy = a[1]; iy <= b[1]; ++iy)
        for (std::int64_t ix = a[0]; ix <= b[0]; ++ix) {
          const Slot* s = find(key(ix, iy, iz));
          if (s == nullptr) continue;
          for (std::uint32_t i = s->start, e = s->start + s->count; i < e; ++i)
            if (dist_sq(q, i) < r2) return true;
        }
    return false;
  }

 private:
  struct Slot {
    std::uint64_t key = kEmpty;
    std::uint32_t start = 0;
    std::uint32_t count = 0;
  };
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static constexpr std::int64_t kMaxDim = (1 << 21) - 1;

  void build(const float* pts, double h) {
    const Eigen::Vector3d lo = origin_;
    Eigen::Vector3d hi = lo;
    for (std::size_t i = 0; i < n_; ++i)
      for (int k = 0; k < 3; ++k) hi[k] = std::max(hi[k], static_cast<double>(pts[3 * i + static_cast<std::size_t>(k)]));
    // 21 bits per packed coordinate.
    h = std::max(h, (hi - lo).maxCoeff() / static_cast<double>(kMaxDim - 1));
    h = std::max(h, 1e-6);
    h_ = h;
    inv_h_ = 1.0 / h;
    for (int k = 0; k < 3; ++k) dims_[k] = static_cast<std::int64_t>(std::floor((hi[k] - lo[k]) * inv_h_)) + 1;

    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      std::array<std::int64_t, 3> c{};
      for (int k = 0; k < 3; ++k)
        c[k] = std::clamp<std::int64_t>(cell_coord(pts[3 * i + static_cast<std::size_t>(k)], k), 0, dims_[k] - 1);
      keyed[i] = {key(c[0], c[1], c[2]), static_cast<std::uint32_t>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    sorted_.assign(3 * n_, 0.0f);
    ids_.assign(n_, 0);
    cells_ = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      if (i == 0 || keyed[i].first != keyed[i - 1].first) ++cells_;
      ids_[i] = keyed[i].second;
      for (int k = 0; k < 3; ++k)
        sorted_[3 * i + static_cast<std::size_t>(k)] = pts[3 * static_cast<std::size_t>(keyed[i].second) + static_cast<std::size_t>(k)];
    }
    std::size_t cap = 16;
    while (cap < 2 * cells_) cap *= 2;
    table_.assign(cap, Slot{});
    mask_ = cap - 1;
    for (std::size_t i = 0; i < n_;) {
      std::size_t j = i;
      while (j < n_ && keyed[j].first == keyed[i].first) ++j;
      std::size_t s = slot_of(keyed[i].first);
      while (table_[s].key != kEmpty) s = (s + 1) & mask_;
      table_[s] = {keyed[i].first, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j - i)};
      i = j;
    }
  }

  std::int64_t cell_coord(double v, int k) const {
    const double c = std::floor((v - origin_[k]) * inv_h_);
    // Far-away queries: keep the arithmetic in range (they are outside the grid anyway).
    return static_cast<std::int64_t>(std::clamp(c, -4.0 * kMaxDim, 4.0 * kMaxDim));
  }
  static std::uint64_t key(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
    return static_cast<std::uint64_t>(ix) | (static_cast<std::uint64_t>(iy) << 21) | (static_cast<std::uint64_t>(iz) << 42);
  }
  std::size_t slot_of(std::uint64_t k) const {
    return static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ULL) >> 20) & mask_;
  }
  const Slot* find(std::uint64_t k) const {
    for (std::size_t s = slot_of(k);; s = (s + 1) & mask_) {
      if (table_[s].key == k) return &table_[s];
      if (table_[s].key == kEmpty) return nullptr;
    }
  }
  float dist_sq(const std::array<float, 3>& q, std::uint32_t i) const {
    const float* v = &sorted_[3 * static_cast<std::size_t>(i)];
    const float dx = q[0] - v[0];
    const float dy = q[1] - v[1];
    const float dz = q[2] - v[2];
    return dx * dx + dy * dy + dz * dz;
  }
  // Cells at Chebyshev distance exactly r from c, clipped to the grid.
  template <class F>
  void for_ring(const std::array<std::int64_t, 3>& c, std::int64_t r, F&& f) const {
    auto lo = [&](int k) { return std::max<std::int64_t>(c[k] - r, 0); };
    auto hi = [&](int k) { return std::min<std::int64_t>(c[k] + r, dims_[k] - 1); };
    for (std::int64_t ix = lo(0); ix <= hi(0); ++ix) {
      const bool edge_x = ix == c[0] - r || ix == c[0] + r;
      for (std::int64_t iy = lo(1); iy <= hi(1); ++iy) {
        const bool edge_xy = edge_x || iy == c[1] - r || iy == c[1] + r;
        if (edge_xy) {
          for (std::int64_t iz = lo(2); iz <= hi(2); ++iz) f(ix, iy, iz);
        } else {
          if (c[2] - r >= 0 && c[2] - r < dims_[2]) f(ix, iy, c[2] - r);
          if (r > 0 && c[2] + r >= 0 && c[2] + r < dims_[2]) f(ix, iy, c[2] + r);
        }
      }
    }
  }

  std::size_t n_ = 0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double h_ = 1.0;
  double inv_h_ = 1.0;
  std::array<std::int64_t, 3> dims_{1, 1, 1};
  std::size_t cells_ = 0;
  std::vector<float> sorted_;
  std::vector<std::uint32_t> ids_;
  std::vector<Slot> table_;
  std::size_t mask_ = 0;
};

}  // namespace

SrmIndex::SrmIndex(const float* points, std::size_t count, SrmIndexKind kind, double voxel_size) {
  if (count > std::numeric_limits<std::uint32_t>::max()) throw InputError("points", "at most 2^32 - 1 points");
  if (count > 0 && points == nullptr) throw InputError("points", "null array");
  if (!std::isfinite(voxel_size)) throw InputError("voxel_size", "must be finite");
  if (kind == SrmIndexKind::kKdTree)
    impl_ = std::make_unique<KdTreeImpl>(points, count);
  else
    impl_ = std::make_unique<VoxelImpl>(points, count, voxel_size);
}

SrmIndex::SrmIndex(const SparseReachableMap& map, SrmIndexKind kind, double voxel_size)
    : SrmIndex(map.p_BE.data(), map.size(), kind, voxel_size) {}

SrmIndex::~SrmIndex() = default;
SrmIndex::SrmIndex(SrmIndex&&) noexcept = default;
SrmIndex& SrmIndex::operator=(SrmIndex&&) noexcept = default;

SrmIndexKind SrmIndex::kind() const { return impl_->kind(); }
std::size_t SrmIndex::size() const { return impl_->size(); }
std::size_t SrmIndex::memory_bytes() const { return impl_->memory_bytes(); }
std::optional<SrmNeighbor> SrmIndex::nearest(const Vec3& p) const { return impl_->nearest(p); }

bool SrmIndex::any_within(const Vec3& p, double d) const {
  if (!(d >= 0) || !std::isfinite(d)) throw InputError("d", "distance must be finite and >= 0");
  return impl_->any_within(p, d);
}

std::optional<std::size_t> SrmIndex::first_outside(std::span<const Vec3> points, double d) const {
  if (!(d >= 0) || !std::isfinite(d)) throw InputError("d", "distance must be finite and >= 0");
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!impl_->any_within(points[i], d)) return i;
  return std::nullopt;
}

bool SrmIndex::all_within(std::span<const Vec3> points, double d) const { return !first_outside(points, d).has_value(); }

}  // namespace throwmap
