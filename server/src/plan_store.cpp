#include "throwmap/server/plan_store.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include "throwmap/error.hpp"
#include "throwmap/random.hpp"
#include "throwmap/server/jobs.hpp"
#include "throwmap/throw_plan_json.hpp"

namespace fs = std::filesystem;

namespace throwmap::server {

PlanStore::PlanStore(fs::path data_dir, const Model& model, std::size_t capacity)
    : dir_(std::move(data_dir) / "plans"), model_(model), capacity_(capacity < 1 ? 1 : capacity) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw StorageError("cannot create '" + dir_.string() + "': " + ec.message(), ec.value(), ec.message());
  std::random_device rd;
  id_state_ = (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^
              static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  load();
}

void PlanStore::load() {
  for (const auto& entry : fs::directory_iterator(dir_)) {
    const fs::path& p = entry.path();
    const std::string stem = p.stem().string();
    if (p.extension() != ".json" || !JobManager::valid_id(stem)) continue;  // atomic-write temporaries and strays
    try {
      auto s = std::make_shared<StoredPlan>();
      s->json = nlohmann::json::parse(read_file_bytes(p));
      s->id = stem;
      s->srm = s->json.at("srm").get<std::string>();
      s->created_unix = s->json.at("created_unix").get<double>();
      s->plan = throw_plan_from_json(s->json, model_);
      plans_.emplace(s->id, std::move(s));
    } catch (const std::exception& e) {
      load_errors_.push_back(p.filename().string() + ": " + e.what());
      std::fprintf(stderr, "throwmap-server: skipping plan %s: %s\n", p.filename().c_str(), e.what());
    }
  }
}

std::shared_ptr<const StoredPlan> PlanStore::add(ThrowPlan plan, std::string srm) {
  auto s = std::make_shared<StoredPlan>();
  s->srm = std::move(srm);
  s->created_unix = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  s->json = to_json(plan, model_);
  s->json["srm"] = s->srm;
  s->json["created_unix"] = s->created_unix;
  // A plan that would not load at the next start must not be accepted now (a value no
  // JSON number holds comes out null): a bug to report, not a plan to lose silently.
  try {
    (void)throw_plan_from_json(s->json, model_);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("the new plan does not read back: ") + e.what());
  }
  s->plan = std::move(plan);
  std::vector<std::string> evicted;
  {
    std::lock_guard lock(mutex_);
    do {
      char buf[17];
      std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(splitmix64(id_state_)));
      s->id = buf;
    } while (plans_.count(s->id));
    s->json["id"] = s->id;
    // Written before it is listed: a plan the API has returned is always on disk.
    write_file_atomic(dir_ / (s->id + ".json"), s->json.dump());
    plans_.emplace(s->id, s);
    while (plans_.size() > capacity_) {
      auto oldest = std::min_element(plans_.begin(), plans_.end(), [](const auto& a, const auto& b) {
        return a.second->created_unix < b.second->created_unix;
      });
      evicted.push_back(oldest->first);
      plans_.erase(oldest);
    }
  }
  for (const std::string& id : evicted) {
    std::error_code ec;
    fs::remove(dir_ / (id + ".json"), ec);
  }
  return s;
}

std::shared_ptr<const StoredPlan> PlanStore::get(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = plans_.find(id);
  return it == plans_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<const StoredPlan>> PlanStore::list() const {
  std::vector<std::shared_ptr<const StoredPlan>> out;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, p] : plans_) out.push_back(p);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a->created_unix > b->created_unix; });
  return out;
}

bool PlanStore::remove(const std::string& id) {
  {
    std::lock_guard lock(mutex_);
    if (!plans_.erase(id)) return false;
  }
  std::error_code ec;
  fs::remove(dir_ / (id + ".json"), ec);
  return true;
}

std::size_t PlanStore::size() const {
  std::lock_guard lock(mutex_);
  return plans_.size();
}

}  // namespace throwmap::server
