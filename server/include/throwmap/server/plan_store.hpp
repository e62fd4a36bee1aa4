// Throw plans made through the API: kept in memory for the routes and persisted as
// <data_dir>/plans/<id>.json (core's plan JSON plus the id, the SRM it used and the
// creation time), written atomically, read back at start. Bounded: the oldest plans are
// dropped from memory and disk past `capacity`.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "throwmap/model.hpp"
#include "throwmap/throw_planner.hpp"

namespace throwmap::server {

struct StoredPlan {
  std::string id;
  std::string srm;  // SRM job id, or "default" (the server's right-arm map)
  double created_unix = 0.0;
  ThrowPlan plan;
  nlohmann::json json;  // to_json(plan) + id, srm, created_unix
};

class PlanStore {
 public:
  PlanStore(std::filesystem::path data_dir, const Model& model, std::size_t capacity);
  PlanStore(const PlanStore&) = delete;
  PlanStore& operator=(const PlanStore&) = delete;

  std::shared_ptr<const StoredPlan> add(ThrowPlan plan, std::string srm);
  std::shared_ptr<const StoredPlan> get(const std::string& id) const;
  std::vector<std::shared_ptr<const StoredPlan>> list() const;  // newest first
  bool remove(const std::string& id);
  std::size_t size() const;
  // Files under plans/ that could not be read back at start (each with the reason).
  const std::vector<std::string>& load_errors() const { return load_errors_; }

 private:
  void load();
  std::filesystem::path dir_;
  const Model& model_;
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const StoredPlan>> plans_;
  std::uint64_t id_state_ = 0;
  std::vector<std::string> load_errors_;
};

// The links of a stored plan's JSON (self, trajectory, csv, poses, feasibility).
nlohmann::json plan_links(const std::string& id);

}  // namespace throwmap::server
