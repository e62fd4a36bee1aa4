#include "throwmap/line_reach_bound.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"

namespace throwmap {

namespace {

// The cover's largest grid: 40 MB of cells, 4 mm cells over a 0.85 m arm's reach (the
// line scan's cost grows with the cells too: minutes at this size).
constexpr double kMaxCells = 1e7;

// A dense grid over the samples' bounding box: per cell, the largest capability of a
// sample within cover_cells cells in every axis (a box max filter, separable per axis).
class CoverGrid {
 public:
  CoverGrid(const std::vector<Vec3>& p, const std::vector<float>& c, const LineReachOptions& o) : cell_(o.cell) {
    Vec3 lo = p.front(), hi = p.front();
    for (const Vec3& x : p) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    const double pad = (o.cover_cells + 1) * o.cell;
    lo_ = lo.array() - pad;
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::ceil((hi[a] + pad - lo_[a]) / o.cell) + 1;
    if (!(cells <= kMaxCells))
      throw InputError("cell", "too fine for the points' extent: " + std::to_string(static_cast<long long>(std::min(cells, 1e18))) +
                                   " cells, at most 10000000");
    for (int a = 0; a < 3; ++a) n_[a] = static_cast<int>(std::ceil((hi[a] + pad - lo_[a]) / o.cell)) + 1;
    v_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2], -1.0f);
    for (std::size_t k = 0; k < p.size(); ++k) {
      float& v = v_[index(cell_of(p[k]))];
      v = std::max(v, c[k]);
    }
    for (int axis = 0; axis < 3; ++axis) dilate(axis, o.cover_cells);
  }

  std::array<int, 3> cell_of(const Vec3& x) const {
    return {static_cast<int>(std::floor((x[0] - lo_[0]) / cell_)), static_cast<int>(std::floor((x[1] - lo_[1]) / cell_)),
            static_cast<int>(std::floor((x[2] - lo_[2]) / cell_))};
  }
  // The cover's value at x (-1 outside the grid: no sample near).
  float at(const Vec3& x) const {
    const auto i = cell_of(x);
    for (int a = 0; a < 3; ++a)
      if (i[a] < 0 || i[a] >= n_[a]) return -1.0f;
    return v_[index(i)];
  }
  Vec3 centre() const { return lo_ + 0.5 * cell_ * Vec3(n_[0], n_[1], n_[2]); }
  double half_diagonal() const { return 0.5 * cell_ * Vec3(n_[0], n_[1], n_[2]).norm(); }

 private:
  std::size_t index(const std::array<int, 3>& i) const {
    return (static_cast<std::size_t>(i[2]) * n_[1] + i[1]) * n_[0] + i[0];
  }
  void dilate(int axis, int r) {
    if (r <= 0) return;
    std::vector<float> out(v_.size());
    std::array<int, 3> i{};
    for (i[2] = 0; i[2] < n_[2]; ++i[2])
      for (i[1] = 0; i[1] < n_[1]; ++i[1])
        for (i[0] = 0; i[0] < n_[0]; ++i[0]) {
          float m = -1.0f;
          std::array<int, 3> j = i;
          for (j[axis] = std::max(0, i[axis] - r); j[axis] <= std::min(n_[axis] - 1, i[axis] + r); ++j[axis])
            m = std::max(m, v_[index(j)]);
          out[index(i)] = m;
        }
    v_ = std::move(out);
  }

  double cell_;
  Vec3 lo_;
  std::array<int, 3> n_{};
  std::vector<float> v_;
};

// The cover sampled along lines parallel to d, spaced cell / 2 apart and stepped
// cell / 4: only the stretches where some sample is near (cover value > 0), each point
// with its cover value and, with a target, the speed a release there needs. Built once;
// every threshold v is then a pass over these points alone.
class LineStrips {
 public:
  LineStrips(const CoverGrid& grid, const Vec3& d, double cell, const ReleaseSpeedNeeded& need) : dt_(0.25 * cell) {
    const Vec3 e1 = d.unitOrthogonal();
    const Vec3 e2 = d.cross(e1);
    const Vec3 o = grid.centre();
    const double R = grid.half_diagonal();
    const double ds = 0.5 * cell;
    const int ns = static_cast<int>(std::ceil(R / ds)), nt = static_cast<int>(std::ceil(R / dt_));
    for (int a = -ns; a <= ns; ++a)
      for (int b = -ns; b <= ns; ++b) {
        const Vec3 base = o + a * ds * e1 + b * ds * e2;
        bool open = false;
        for (int k = -nt; k <= nt; ++k) {
          const Vec3 x = base + k * dt_ * d;
          const float c = grid.at(x);
          if (!(c > 0.0f)) {
            open = false;
            continue;
          }
          if (!open) strips_.emplace_back();
          open = true;
          strips_.back().push_back({c, need ? static_cast<float>(need(x)) : 0.0f});
        }
      }
  }

  // The least need over the points (infinite without any).
  double min_need() const {
    float m = std::numeric_limits<float>::infinity();
    for (const auto& strip : strips_)
      for (const Point& x : strip) m = std::min(m, x.need);
    return m;
  }

  // The longest run of points with cover >= v (that passes a point whose need is <= v,
  // with `use_need`); stops early once `enough` is reached (enough <= 0: the longest).
  double longest(float v, double enough, bool use_need) const {
    double best = 0.0;
    for (const auto& strip : strips_) {
      int run = -1;  // covered steps in a row, minus one (the run's length in steps)
      bool releasable = !use_need;
      for (const Point& x : strip) {
        if (x.cover >= v) {
          ++run;
          releasable = releasable || x.need <= v;
          if (releasable) best = std::max(best, run * dt_);
          if (enough > 0 && best >= enough) return best;
        } else {
          run = -1;
          releasable = !use_need;
        }
      }
    }
    return best;
  }

 private:
  struct Point {
    float cover;
    float need;
  };
  double dt_;
  std::vector<std::vector<Point>> strips_;
};

void check_input(const std::vector<Vec3>& p_W, const std::vector<float>& capability, const LineReachOptions& o) {
  if (p_W.size() != capability.size()) throw InputError("capability", "must have one value per hand point");
  for (const Vec3& p : p_W)
    if (!p.allFinite()) throw InputError("points", "must be finite");
  if (!(o.cell > 0) || !std::isfinite(o.cell)) throw InputError("cell", "must be > 0");
  if (o.cover_cells < 0) throw InputError("cover_cells", "must be >= 0");
  if (!(o.line_time > 0) || !std::isfinite(o.line_time)) throw InputError("line_time", "must be > 0");
  if (!(o.tolerance > 0) || !std::isfinite(o.tolerance)) throw InputError("tolerance", "must be > 0");
}

}  // namespace

ReleaseSpeedNeeded release_speed_needed(const ReleaseRequest& to_target, ThrowStyle style, const ArmFrame* arm) {
  std::optional<ArmFrame> frame;
  if (arm) frame = *arm;
  return [to_target, style, frame](const Vec3& p) {
    ReleaseRequest here = to_target;
    here.p_WR = p;
    const ReleaseVelocity v = solve_release_velocity(here);
    if (!v.ok() || (frame && !matches_style(style, *frame, p, v.V_W))) return std::numeric_limits<double>::infinity();
    return v.speed;
  };
}

std::vector<Vec3> srm_hand_points_W(const Model& model, const SparseReachableMap& map) {
  const SrmBinding binding = bind_srm(model, map.header);
  KinematicsData kin(model);
  forward_kinematics(model, binding.q_template, kin);
  const Iso3 X_WB = kin.X_WL[static_cast<std::size_t>(binding.chain.base_link)];
  std::vector<Vec3> p_W(map.size());
  for (std::size_t k = 0; k < map.size(); ++k) p_W[k] = X_WB * map.point(k).cast<double>();
  return p_W;
}

double cover_fraction(const std::vector<Vec3>& p_W, const std::vector<float>& capability,
                      const std::vector<Vec3>& probe_p_W, const std::vector<float>& probe_capability, double v,
                      const LineReachOptions& o) {
  check_input(p_W, capability, o);
  check_input(probe_p_W, probe_capability, o);
  std::size_t reach = 0, covered = 0;
  if (p_W.empty()) return probe_p_W.empty() ? 1.0 : 0.0;
  const CoverGrid grid(p_W, capability, o);
  for (std::size_t k = 0; k < probe_p_W.size(); ++k) {
    if (!(probe_capability[k] >= v)) continue;
    ++reach;
    if (grid.at(probe_p_W[k]) >= static_cast<float>(v)) ++covered;
  }
  return reach == 0 ? 1.0 : static_cast<double>(covered) / static_cast<double>(reach);
}

LineReachBound line_reach_bound(const std::vector<Vec3>& p_W, const std::vector<float>& capability, const Vec3& d_W,
                                const LineReachOptions& o, const ReleaseSpeedNeeded& speed_needed) {
  check_input(p_W, capability, o);
  if (!d_W.allFinite() || !(d_W.norm() > 1e-12)) throw InputError("direction", "must be a finite, non-zero vector");

  LineReachBound out;
  for (float c : capability) out.pointwise_speed = std::max(out.pointwise_speed, static_cast<double>(c));
  if (p_W.empty() || !(out.pointwise_speed > 0)) return out;
  const Vec3 d = d_W.normalized();
  const CoverGrid grid(p_W, capability, o);
  const LineStrips strips(grid, d, o.cell, speed_needed);
  // holds(v): a segment of length v t_e at speed v; monotone (the cover shrinks and the
  // segment grows with v), so bisect on [0, pointwise_speed].
  auto holds = [&](double v) {
    return strips.longest(static_cast<float>(v), v * o.line_time, false) >= v * o.line_time;
  };
  double lo = 0.0, hi = out.pointwise_speed;
  if (holds(hi)) {
    lo = hi;
  } else {
    while (hi - lo > o.tolerance) {
      const double mid = 0.5 * (lo + hi);
      (holds(mid) ? lo : hi) = mid;
    }
  }
  out.line_speed = lo;
  out.line_length = strips.longest(static_cast<float>(lo), 0.0, false);
  out.samples_at_line_speed = static_cast<std::size_t>(
      std::count_if(capability.begin(), capability.end(), [&](float c) { return c >= lo; }));
  if (!speed_needed) return out;
  // Not monotone in v (a faster line needs a longer cover but suffices from farther), so
  // scan v upwards, in steps of `tolerance`, from the least need of any point a line can
  // pass to line_speed, above which no line of that length is covered at all.
  const double v_low = strips.min_need();
  if (!std::isfinite(v_low)) return out;
  for (double v = std::max(v_low, o.tolerance); v <= out.line_speed + o.tolerance; v += o.tolerance) {
    const double length = std::min(v, out.line_speed) * o.line_time;
    if (strips.longest(static_cast<float>(std::min(v, out.line_speed)), length, true) >= length) {
      out.target_speed = v;
      break;
    }
  }
  return out;
}

}  // namespace throwmap
