// The allowed-collision matrix: link pairs never checked, with the reason. Adjacent
// links, pairs that never collide and pairs always in collision are found by sampling,
// like MoveIt's setup assistant; the sampling seed and count are kept with the result.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "throwmap/collision_mode.hpp"
#include "throwmap/model.hpp"

namespace throwmap {

enum class AllowReason : std::uint8_t {
  kNone = 0,      // checked
  kAdjacent,      // parent and child (or linked through fixed joints only)
  kNever,         // no collision in any sampled configuration
  kAlways,        // in collision in every sampled configuration
  kNoGeometry,    // a link without geometry in this mode
  kUser,          // allowed by the caller
  kDefault,       // in collision at the home pose and in most samples (structural proxy overlap)
};
const char* to_string(AllowReason r);

class AllowedCollisionMatrix {
 public:
  AllowedCollisionMatrix() = default;
  explicit AllowedCollisionMatrix(int num_links);

  int size() const { return n_; }
  bool allowed(int a, int b) const { return reason(a, b) != AllowReason::kNone; }
  AllowReason reason(int a, int b) const { return cells_[static_cast<std::size_t>(a * n_ + b)]; }
  void set(int a, int b, AllowReason r);

  // Provenance of sampled entries (0 when none were sampled).
  std::uint64_t seed = 0;
  std::uint64_t samples = 0;
  std::string mode;           // collision mode the sampling used ("proxy" / "mesh")
  double inflation = 0.0;
  std::uint64_t model_hash = 0;

  // Counts per reason, for `model check`.
  std::vector<std::pair<AllowReason, int>> stats() const;

 private:
  int n_ = 0;
  std::vector<AllowReason> cells_;
};

// Adjacent pairs only: parent-child links, and links joined through fixed joints.
AllowedCollisionMatrix adjacent_acm(const Model& model);

// JSON file: {model_hash, seed, samples, mode, inflation, pairs: [{a, b, reason}]}
// (link names, so a file survives re-ordering). Throws InputError on unknown links or
// a foreign model hash when `expect_hash` is non-zero.
void save_acm(const AllowedCollisionMatrix& acm, const Model& model, const std::filesystem::path& path);
std::string acm_to_json(const AllowedCollisionMatrix& acm, const Model& model);  // save_acm's text
AllowedCollisionMatrix load_acm(const Model& model, const std::filesystem::path& path,
                                std::uint64_t expect_hash = 0);

// The shipped ACM: acm.json next to the model's URDF.
std::filesystem::path default_acm_path(const Model& model, CollisionMode mode = CollisionMode::kProxy);
// That file when it exists, parses and carries model.hash(); otherwise nullopt and
// `why` says what was wrong (callers fall back to adjacent_acm and warn).
std::optional<AllowedCollisionMatrix> try_load_default_acm(const Model& model, std::string& why,
                                                            CollisionMode mode = CollisionMode::kProxy);
// The shipped ACM, required: InputError (field "acm") saying why it cannot be used.
AllowedCollisionMatrix load_default_acm(const Model& model, CollisionMode mode = CollisionMode::kProxy);

// Model hashes are written as 16 lower-case hex digits ("0x" prefix-free).
std::string hash_to_hex(std::uint64_t hash);

}  // namespace throwmap
