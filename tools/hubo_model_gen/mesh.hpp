// Triangle meshes for the generator: superquadric lat-long tessellation, mirroring,
// validation (closed, consistently outward, no duplicate vertices) and binary STL output.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "vec3.hpp"

namespace genmodel {

struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
};

inline int to_int(std::size_t n) { return static_cast<int>(n); }

inline void append(Mesh& into, const Mesh& part) {
  const int base = to_int(into.vertices.size());
  into.vertices.insert(into.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (const auto& t : part.triangles) into.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

// Reflection y -> -y. A reflection reverses orientation, so each triangle's winding is
// reversed to keep the normals pointing outward.
inline Mesh mirror_y(const Mesh& m) {
  Mesh out = m;
  for (auto& v : out.vertices) v.y = -v.y;
  for (auto& t : out.triangles) std::swap(t[1], t[2]);
  return out;
}

// Signed power S(x, e) = sign(x) |x|^e, the building block of superquadrics.
inline double signed_pow(double x, double e) { return std::copysign(std::pow(std::abs(x), e), x); }

// Lat-long grid size for a superquadric: M longitudes (a multiple of 4, so the four
// side extremes are grid vertices) and N latitude bands (even, so the equator is a ring);
// N-1 rings plus two pole vertices give 2 M (N-1) triangles.
struct GridSize {
  int longitudes = 0;  // M
  int bands = 0;       // N
  int triangles() const { return 2 * longitudes * (bands - 1); }
  int vertices() const { return longitudes * (bands - 1) + 2; }
};

// The grid whose triangle count is closest to `target` with M/N in [ratio_lo, ratio_hi]
// (2 makes the quads roughly square on a sphere: longitude spans 2 pi, latitude pi).
// Ties go to the ratio closest to 2, then to the smaller M, so the choice is deterministic.
inline GridSize choose_grid(int target, double ratio_lo = 1.5, double ratio_hi = 2.5) {
  GridSize best;
  long best_err = -1;
  double best_ratio_dev = 0.0;
  for (int m = 4; m <= 1024; m += 4) {
    for (int n = 4; n <= 512; n += 2) {
      const double ratio = static_cast<double>(m) / static_cast<double>(n);
      if (ratio < ratio_lo || ratio > ratio_hi) continue;
      const GridSize g{m, n};
      const long err = std::labs(static_cast<long>(g.triangles()) - static_cast<long>(target));
      const double dev = std::abs(ratio - 2.0);
      if (best_err < 0 || err < best_err || (err == best_err && dev < best_ratio_dev)) {
        best = g;
        best_err = err;
        best_ratio_dev = dev;
      }
    }
  }
  return best;
}

// Exact (cos, sin) of 2 pi j / M for M a multiple of 4: the angle is reduced to the first
// quadrant and rotated back by quarter turns, so the quarter points are exactly (+-1, 0),
// (0, +-1) and the grid is exactly symmetric.
inline std::pair<double, double> longitude_cs(int j, int m) {
  const int quarter = m / 4;
  const int q = j / quarter;
  const double phi = 2.0 * std::numbers::pi * static_cast<double>(j % quarter) / static_cast<double>(m);
  const double c = std::cos(phi);
  const double s = std::sin(phi);
  switch (q) {
    case 0: return {c, s};
    case 1: return {-s, c};
    case 2: return {-c, -s};
    default: return {s, -c};
  }
}

// Exact (cos, sin) of the latitude eta_i = pi (i - N/2) / N, mirror-symmetric about the equator.
inline std::pair<double, double> latitude_cs(int i, int n) {
  const int k = i - n / 2;
  const double phi = std::numbers::pi * static_cast<double>(std::abs(k)) / static_cast<double>(n);
  const double s = std::sin(phi);
  return {std::cos(phi), k < 0 ? -s : s};
}

// Superquadric with a round-ish cross-section about axis `axis` (0 = x, 1 = y, 2 = z):
//   ( |u/a|^r + |v/b|^r )^(t/r) + |w/c|^t = 1,
// w the axis coordinate, (u, v) the cross-section (a cyclic permutation of x, y, z, so
// handedness is kept). r = 2 gives an elliptic cross-section, larger r and t square it off.
// Parametrisation (eta latitude, omega longitude), which satisfies the equation exactly:
//   u = S(cos eta, 2/t) S(cos omega, 2/r),  v = S(cos eta, 2/t) S(sin omega, 2/r),  w = S(sin eta, 2/t).
// Exponents >= 1 give a convex solid, >= 2 a smooth one.
struct Superquadric {
  int axis = 2;
  double r = 2.0;  // cross-section exponent
  double t = 2.0;  // profile exponent along the axis
};

// Unit superquadric in [-1, 1]^3 (x, y, z order), tessellated on the grid g. Every extreme
// point (+-1 on each axis) is a grid vertex with a coordinate of exactly +-1.
// Vertex order: south pole, rings from south to north (M each, longitude 0 first), north pole.
inline Mesh unit_superquadric(const Superquadric& sq, const GridSize& g) {
  const int m = g.longitudes;
  const int n = g.bands;
  const double el = 2.0 / sq.t;
  const double ec = 2.0 / sq.r;
  auto place = [&](double u, double v, double w) -> Vec3 {
    switch (sq.axis) {
      case 0: return {w, u, v};
      case 1: return {v, w, u};
      default: return {u, v, w};
    }
  };
  Mesh mesh;
  mesh.vertices.reserve(static_cast<std::size_t>(g.vertices()));
  mesh.vertices.push_back(place(0.0, 0.0, -1.0));
  for (int i = 1; i < n; ++i) {
    const auto [ce, se] = latitude_cs(i, n);
    const double rho = signed_pow(ce, el);
    const double w = signed_pow(se, el);
    for (int j = 0; j < m; ++j) {
      const auto [co, so] = longitude_cs(j, m);
      mesh.vertices.push_back(place(rho * signed_pow(co, ec), rho * signed_pow(so, ec), w));
    }
  }
  mesh.vertices.push_back(place(0.0, 0.0, 1.0));

  // Ring i (1..N-1) vertex j sits at index 1 + (i-1) M + j. With omega running from u
  // towards v and eta upwards, d/domega x d/deta points outward, so a quad
  // A=(i,j) B=(i,j+1) C=(i+1,j+1) D=(i+1,j) splits into the outward triangles ABC, ACD.
  auto at = [m](int ring, int j) { return 1 + (ring - 1) * m + (j % m); };
  const int south = 0;
  const int north = g.vertices() - 1;
  mesh.triangles.reserve(static_cast<std::size_t>(g.triangles()));
  for (int j = 0; j < m; ++j) mesh.triangles.push_back({south, at(1, j + 1), at(1, j)});
  for (int i = 1; i + 1 < n; ++i) {
    for (int j = 0; j < m; ++j) {
      mesh.triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
      mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
    }
  }
  for (int j = 0; j < m; ++j) mesh.triangles.push_back({at(n - 1, j), at(n - 1, j + 1), north});
  return mesh;
}

struct Box {
  Vec3 min;
  Vec3 max;
  Vec3 centre() const { return 0.5 * (min + max); }
  Vec3 half() const { return 0.5 * (max - min); }
};

// Maps unit coordinates s in [-1, 1] into the box; s = +-1 lands exactly on max / min
// so the mesh's bounding box is the published one to the last bit.
inline double box_coord(double lo, double hi, double s) {
  if (s == 1.0) return hi;
  if (s == -1.0) return lo;
  return 0.5 * (lo + hi) + 0.5 * (hi - lo) * s;
}

inline Mesh superquadric_in_box(const Superquadric& sq, const GridSize& g, const Box& box) {
  Mesh mesh = unit_superquadric(sq, g);
  for (auto& v : mesh.vertices) {
    v = {box_coord(box.min.x, box.max.x, v.x), box_coord(box.min.y, box.max.y, v.y),
         box_coord(box.min.z, box.max.z, v.z)};
  }
  return mesh;
}

// Superquadric with semi-axes `half` in a rotated frame: p = centre + R (half .* s).
// R must be a proper rotation (det +1) so the winding stays outward.
inline Mesh superquadric_posed(const Superquadric& sq, const GridSize& g, const Vec3& centre, const Vec3& half,
                               const Rot3& rot) {
  Mesh mesh = unit_superquadric(sq, g);
  for (auto& v : mesh.vertices) v = centre + rot * Vec3{half.x * v.x, half.y * v.y, half.z * v.z};
  return mesh;
}

inline Box bounding_box(const Mesh& m) {
  Box b{m.vertices.front(), m.vertices.front()};
  for (const auto& v : m.vertices) {
    for (std::size_t k = 0; k < 3; ++k) {
      b.min[k] = std::min(b.min[k], v[k]);
      b.max[k] = std::max(b.max[k], v[k]);
    }
  }
  return b;
}

// The float nearest to v, as a double. The float goes through a volatile because GCC 12's
// SLP vectorizer (on from -O2) turns adjacent (double)(float)x round trips into plain copies,
// skipping the rounding, which made Debug and Release output differ.
inline double round_to_float(double v) {
  const volatile float f = static_cast<float>(v);
  return static_cast<double>(f);
}

// What the STL stores: every coordinate rounded to float.
inline Vec3 float_rounded(const Vec3& v) { return {round_to_float(v.x), round_to_float(v.y), round_to_float(v.z)}; }

inline Mesh float_rounded(const Mesh& m) {
  Mesh out = m;
  for (auto& v : out.vertices) v = float_rounded(v);
  return out;
}

// Signed volume by the divergence theorem: V = 1/6 sum a . (b x c); positive when every
// triangle winds counter-clockwise seen from outside.
inline double signed_volume(const Mesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles) {
    const Vec3& a = m.vertices[static_cast<std::size_t>(t[0])];
    const Vec3& b = m.vertices[static_cast<std::size_t>(t[1])];
    const Vec3& c = m.vertices[static_cast<std::size_t>(t[2])];
    v += dot(a, cross(b, c));
  }
  return v / 6.0;
}

// Checks what the STL will hold (float coordinates): no two vertices share a position
// (STL readers weld by position), no zero-area triangle, every directed edge used once and
// its reverse once (closed, consistently oriented 2-manifold), positive volume.
inline void validate_closed_mesh(const Mesh& mesh, const std::string& name) {
  const Mesh m = float_rounded(mesh);
  std::map<std::array<double, 3>, int> seen;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const auto& v = m.vertices[i];
    if (!seen.emplace(std::array<double, 3>{v.x, v.y, v.z}, to_int(i)).second)
      throw std::runtime_error(name + ": duplicate vertex position at index " + std::to_string(i));
  }
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : m.triangles) {
    const Vec3& a = m.vertices[static_cast<std::size_t>(t[0])];
    const Vec3& b = m.vertices[static_cast<std::size_t>(t[1])];
    const Vec3& c = m.vertices[static_cast<std::size_t>(t[2])];
    if (!(norm(cross(b - a, c - a)) > 0.0)) throw std::runtime_error(name + ": degenerate triangle");
    for (int k = 0; k < 3; ++k) ++edges[{t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}];
  }
  for (const auto& [e, count] : edges) {
    const auto rev = edges.find({e.second, e.first});
    if (count != 1 || rev == edges.end() || rev->second != 1)
      throw std::runtime_error(name + ": edge " + std::to_string(e.first) + "-" + std::to_string(e.second) +
                               " is not shared by exactly two oppositely oriented triangles");
  }
  if (!(signed_volume(m) > 0.0)) throw std::runtime_error(name + ": not outward (signed volume <= 0)");
}

// Binary STL: 80-byte header, uint32 triangle count, then per triangle the unit normal,
// three vertices (12 float32, little-endian) and a zero uint16 attribute. The header is
// fixed text, so the file depends only on the geometry.
inline void write_stl(const std::filesystem::path& path, const std::string& header_text, const Mesh& mesh) {
  std::string bytes;
  bytes.reserve(84 + 50 * mesh.triangles.size());
  std::string header = header_text.substr(0, 80);
  header.resize(80, ' ');
  bytes += header;
  auto put_u32 = [&bytes](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<char>((v >> (8 * k)) & 0xFFu));
  };
  auto put_f32 = [&put_u32](double v) { put_u32(std::bit_cast<std::uint32_t>(static_cast<float>(v))); };
  put_u32(static_cast<std::uint32_t>(mesh.triangles.size()));
  const Mesh m = float_rounded(mesh);
  for (const auto& t : m.triangles) {
    const Vec3& a = m.vertices[static_cast<std::size_t>(t[0])];
    const Vec3& b = m.vertices[static_cast<std::size_t>(t[1])];
    const Vec3& c = m.vertices[static_cast<std::size_t>(t[2])];
    const Vec3 nrm = normalized(cross(b - a, c - a));
    for (const Vec3& v : {nrm, a, b, c}) {
      put_f32(v.x);
      put_f32(v.y);
      put_f32(v.z);
    }
    bytes.push_back('\0');
    bytes.push_back('\0');
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("error writing " + path.string());
}

}  // namespace genmodel
