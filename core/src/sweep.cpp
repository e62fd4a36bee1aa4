#include "throwmap/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <mutex>
#include <numbers>
#include <sstream>
#include <thread>

#include "throwmap/atomic_file.hpp"
#include "throwmap/chain.hpp"
#include "throwmap/error.hpp"
#include "throwmap/random.hpp"
#include "throwmap/throw_plan_json.hpp"

namespace throwmap {

namespace {

using ojson = nlohmann::ordered_json;

constexpr const char* kFormat = "throwmap-sweep-1";
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

bool parse_double(std::string_view text, double& v) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  const char* first = t.data();
  if (*first == '+') ++first;
  const auto r = std::from_chars(first, t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size() && std::isfinite(v);
}

bool parse_int(std::string_view text, long long& v) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const auto p = s.find(sep, start);
    out.push_back(s.substr(start, p == std::string_view::npos ? std::string_view::npos : p - start));
    if (p == std::string_view::npos) break;
    start = p + 1;
  }
  return out;
}

std::string hex16(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// Shortest text that reads back as the same double (std::to_chars).
std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

ojson ordered(const nlohmann::json& j) { return ojson::parse(j.dump()); }

ojson number_or_null(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

std::string read_text(const std::filesystem::path& p, const std::string& field) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(field, "cannot read '" + p.string() + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The first path at which two JSON values differ ("" when equal).
std::string first_difference(const ojson& a, const ojson& b, const std::string& path) {
  if (a == b) return {};
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string sub = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key())) return sub;
      const std::string d = first_difference(it.value(), b.at(it.key()), sub);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) return path.empty() ? it.key() : path + "." + it.key();
  }
  return path.empty() ? "(the whole definition)" : path;
}

}  // namespace

SrmRequest chain_srm_request(const Model& model, const std::string& chain_base, const std::string& chain_tip,
                             std::uint64_t samples, std::uint64_t seed) {
  const Chain chain = make_chain(model, chain_base, chain_tip);
  SrmRequest r;
  r.chain_base = model.links[static_cast<std::size_t>(chain.base_link)].name;
  r.chain_tip = chain_tip;
  for (int j : chain.joints) r.active_joints.push_back(model.joints[static_cast<std::size_t>(j)].name);
  r.samples = samples;
  r.seed = seed;
  return r;
}

// ---- grid ----

double SweepAxis::value(int k) const {
  if (n <= 1) return min;
  // Both ends exact: MIN at k = 0, MAX at k = n - 1.
  if (k == n - 1) return max;
  return min + (max - min) * static_cast<double>(k) / static_cast<double>(n - 1);
}

SweepAxis parse_sweep_axis(std::string_view text, const std::string& field) {
  const auto parts = split(text, ':');
  if (parts.size() != 3)
    throw InputError(field, "'" + std::string(text) + "' is not MIN:MAX:N (e.g. 1.5:4:6)");
  SweepAxis a;
  long long n = 0;
  if (!parse_double(parts[0], a.min)) throw InputError(field, "MIN '" + std::string(parts[0]) + "' is not a finite number");
  if (!parse_double(parts[1], a.max)) throw InputError(field, "MAX '" + std::string(parts[1]) + "' is not a finite number");
  if (!parse_int(parts[2], n)) throw InputError(field, "N '" + std::string(parts[2]) + "' is not an integer");
  if (n < 1) throw InputError(field, "N must be at least 1 (an empty grid has no targets)");
  if (n > 100000) throw InputError(field, "N must be at most 100000");
  if (a.max < a.min) throw InputError(field, "MAX must be >= MIN");
  if (n == 1 && a.max != a.min) throw InputError(field, "N = 1 needs MIN = MAX (one value)");
  a.n = static_cast<int>(n);
  return a;
}

SweepGrid make_sweep_grid(const SweepAxis& x, const SweepAxis& y) {
  if (x.n < 1) throw InputError("--x", "the grid is empty (N must be at least 1)");
  if (y.n < 1) throw InputError("--y", "the grid is empty (N must be at least 1)");
  if (static_cast<std::size_t>(x.n) * static_cast<std::size_t>(y.n) > kMaxSweepTargets)
    throw InputError("--x", "the grid has more than " + std::to_string(kMaxSweepTargets) + " targets");
  SweepGrid g;
  g.kind = "grid";
  g.x = x;
  g.y = y;
  g.targets.reserve(static_cast<std::size_t>(x.n) * static_cast<std::size_t>(y.n));
  for (int ix = 0; ix < x.n; ++ix)
    for (int iy = 0; iy < y.n; ++iy) g.targets.push_back({x.value(ix), y.value(iy), ix, iy});
  return g;
}

SweepGrid parse_sweep_targets_csv(std::string_view text, const std::string& field) {
  SweepGrid g;
  g.kind = "list";
  int line_no = 0;
  for (std::string_view line : split(text, '\n')) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto cells = split(t, ',');
    if (g.targets.empty() && cells.size() == 2 && trim(cells[0]) == "x" && trim(cells[1]) == "y") continue;
    SweepTarget target;
    if (cells.size() != 2 || !parse_double(cells[0], target.x) || !parse_double(cells[1], target.y))
      throw InputError(field, "line " + std::to_string(line_no) + ": '" + t + "' is not 'x,y' (two finite numbers in metres)");
    if (g.targets.size() >= kMaxSweepTargets)
      throw InputError(field, "more than " + std::to_string(kMaxSweepTargets) + " targets");
    g.targets.push_back(target);
  }
  if (g.targets.empty()) throw InputError(field, "no targets (the list is empty)");
  return g;
}

SweepShard parse_sweep_shard(std::string_view text, const std::string& field) {
  const auto parts = split(text, '/');
  long long i = 0, n = 0;
  if (parts.size() != 2 || !parse_int(parts[0], i) || !parse_int(parts[1], n))
    throw InputError(field, "'" + std::string(text) + "' is not I/N (e.g. 0/4)");
  if (n < 1) throw InputError(field, "N must be at least 1");
  if (n > 100000) throw InputError(field, "N must be at most 100000");
  if (i < 0 || i >= n) throw InputError(field, "the shard index I must satisfy 0 <= I < N (got " + std::string(text) + ")");
  return {static_cast<int>(i), static_cast<int>(n)};
}

std::vector<std::size_t> sweep_shard_indices(std::size_t total, const SweepShard& shard) {
  TM_ASSERT(shard.count >= 1 && shard.index >= 0 && shard.index < shard.count);
  std::vector<std::size_t> out;
  for (std::size_t i = static_cast<std::size_t>(shard.index); i < total; i += static_cast<std::size_t>(shard.count))
    out.push_back(i);
  return out;
}

// ---- definition ----

ThrowRequest sweep_base_request(double target_z) {
  ThrowRequest r;
  r.budget_ms = kSweepDefaultBudgetMs;
  r.max_candidates = kSweepDefaultMaxCandidates;
  r.p_WT = Vec3(0.0, 0.0, target_z);
  return r;
}

ojson to_json(const SweepDefinition& d, const Model& model) {
  ojson j;
  j["format"] = kFormat;
  j["model_hash"] = hex16(model.hash());
  j["srm"] = {{"chain_base", d.srm.chain_base},
              {"chain_tip", d.srm.chain_tip},
              {"active_joints", d.srm.active_joints},
              {"samples", d.srm.samples},
              {"seed", d.srm.seed}};
  ojson grid;
  grid["kind"] = d.grid.kind;
  if (d.grid.kind == "grid") {
    grid["x"] = {{"min", d.grid.x.min}, {"max", d.grid.x.max}, {"n", d.grid.x.n}};
    grid["y"] = {{"min", d.grid.y.min}, {"max", d.grid.y.max}, {"n", d.grid.y.n}};
  } else {
    ojson list = ojson::array();
    for (const SweepTarget& t : d.grid.targets) list.push_back(ojson::array({t.x, t.y}));
    grid["targets"] = std::move(list);
  }
  j["grid"] = std::move(grid);
  j["targets"] = d.grid.targets.size();
  // The template without what each target replaces (its x, y and seed).
  ThrowRequest canonical = d.request;
  canonical.p_WT.x() = 0.0;
  canonical.p_WT.y() = 0.0;
  canonical.seed = 0;
  j["request"] = ordered(to_json(canonical, model));
  j["seed"] = d.seed;
  j["simulate"] = d.simulate;
  j["monte_carlo"] = {{"runs", d.monte_carlo},
                      {"within_radius", d.within_radius},
                      {"release_jitter_s", d.mc.release_jitter_s},
                      {"tracking_noise_rad", d.mc.tracking_noise_rad},
                      {"gain_jitter", d.mc.gain_jitter},
                      {"mass_jitter", d.mc.mass_jitter}};
  return j;
}

std::string sweep_definition_key(const ojson& definition) {
  const std::string text = definition.dump();
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return hex16(h);
}

std::uint64_t sweep_target_seed(std::uint64_t sweep_seed, std::size_t index, int stream) {
  SampleRng rng(sweep_seed, static_cast<std::uint64_t>(index));
  std::uint64_t v = rng.next_u64();
  for (int s = 0; s < stream; ++s) v = rng.next_u64();
  return v;
}

// ---- running ----

const std::vector<std::string>& sweep_columns() {
  static const std::vector<std::string> columns = {
      "index", "ix", "iy", "x", "y", "z",
      "status", "executable", "limit_ratio", "margin", "velocity_ratio", "torque_ratio", "worst_joint",
      "release_speed", "pitch_deg", "yaw_deg", "release_x", "release_y", "release_z", "plan_landing_miss",
      "candidates_tried", "lines_optimised", "stopped_by",
      "sim_status", "sim_landing_error", "sim_release_speed_error", "sim_torque_events", "sim_shutdowns",
      "mc_runs", "mc_landed", "mc_mean_error", "mc_p90_error", "mc_within", "mc_cep50", "mc_shutdown_rate",
      "why"};
  return columns;
}

ojson sweep_row(const SweepContext& c, ThrowPlanner& planner, const SweepDefinition& d, std::size_t index,
                const std::stop_token& stop) {
  TM_ASSERT(c.model != nullptr && index < d.grid.targets.size());
  const SweepTarget& target = d.grid.targets[index];
  ThrowRequest request = d.request;
  request.p_WT.x() = target.x;
  request.p_WT.y() = target.y;
  request.seed = sweep_target_seed(d.seed, index, 0);
  // The bound costs a few tenths of a second a target, more than most rows' own search.
  request.explain_bound = false;
  const ThrowPlan plan = planner.plan(request);

  ojson row;
  for (const std::string& k : sweep_columns()) row[k] = nullptr;
  row["index"] = index;
  if (target.ix >= 0) row["ix"] = target.ix;
  if (target.iy >= 0) row["iy"] = target.iy;
  row["x"] = target.x;
  row["y"] = target.y;
  row["z"] = request.p_WT.z();
  row["status"] = to_string(plan.status);
  const bool has_trajectory = plan.status == PlanStatus::kOk && !plan.q.empty();
  row["executable"] = has_trajectory && plan.feasible;
  if (plan.release.ok()) {
    // The release the plan throws with (when nothing was found: the nominal one it needed).
    row["release_speed"] = plan.release.speed;
    row["pitch_deg"] = plan.release.pitch * kRadToDeg;
    row["yaw_deg"] = plan.release.yaw * kRadToDeg;
  }
  row["candidates_tried"] = plan.candidates_tried;
  row["lines_optimised"] = plan.lines_optimised;
  row["stopped_by"] = plan.stopped_by;
  if (!plan.why.empty()) row["why"] = plan.why;
  if (has_trajectory) {
    row["limit_ratio"] = plan.limit_ratio;
    row["margin"] = 1.0 - plan.limit_ratio;
    double v = 0.0, t = 0.0, worst = -1.0;
    std::string worst_joint;
    for (const JointFeasibility& f : plan.feasibility) {
      v = std::max(v, f.velocity_ratio());
      t = std::max(t, f.torque_ratio());
      if (f.ratio() > worst) {
        worst = f.ratio();
        worst_joint = f.name;
      }
    }
    row["velocity_ratio"] = v;
    row["torque_ratio"] = t;
    row["worst_joint"] = worst_joint;
    row["release_x"] = plan.p_WR_actual.x();
    row["release_y"] = plan.p_WR_actual.y();
    row["release_z"] = plan.p_WR_actual.z();
    row["plan_landing_miss"] = plan.landing_miss;
  }
  if (!has_trajectory || (!d.simulate && d.monte_carlo <= 0)) return row;

  const CommandTrajectory commands = command_trajectory(plan);
  SimulationOptions so;
  so.record_every = 0;
  so.stop = stop;
  so.floor_z = c.floor_z;
  so.feedforward = c.feedforward;
  if (d.simulate) {
    const SimulationResult s = simulate_throw(*c.model, c.limits, commands, so);
    row["sim_status"] = to_string(s.status);
    if (s.landed) row["sim_landing_error"] = number_or_null(s.landing_error);
    if (s.released && plan.release.speed > 0)
      row["sim_release_speed_error"] = number_or_null(s.release_v_W.norm() / plan.release.speed - 1.0);
    row["sim_torque_events"] = s.torque_events.size();
    row["sim_shutdowns"] = s.shutdowns.size();
  }
  if (d.monte_carlo > 0) {
    MonteCarloOptions mc = d.mc;
    mc.runs = d.monte_carlo;
    mc.seed = sweep_target_seed(d.seed, index, 1);
    mc.threads = 1;  // targets run in parallel instead
    const MonteCarloResult m = simulate_monte_carlo(*c.model, c.limits, commands, so, mc);
    std::vector<double> errors;
    int within = 0;
    for (const MonteCarloRun& r : m.runs)
      if (r.status == SimulationStatus::kLanded) {
        errors.push_back(r.landing_error);
        within += r.landing_error <= d.within_radius;
      }
    std::sort(errors.begin(), errors.end());
    row["mc_runs"] = m.runs.size();
    row["mc_landed"] = m.landed;
    row["mc_within"] = m.runs.empty() ? 0.0 : static_cast<double>(within) / static_cast<double>(m.runs.size());
    row["mc_shutdown_rate"] = m.shutdown_rate;
    if (!errors.empty()) {
      row["mc_mean_error"] = number_or_null(m.mean_error);
      // Nearest rank: the smallest error at least 90 % of the landed runs reach.
      const auto k = static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(errors.size()))) - 1;
      row["mc_p90_error"] = number_or_null(errors[std::min(k, errors.size() - 1)]);
      row["mc_cep50"] = number_or_null(m.cep50);
    }
  }
  return row;
}

std::vector<ojson> run_sweep(const SweepContext& c, const SweepDefinition& d, const std::vector<std::size_t>& indices,
                             const SweepRunOptions& options) {
  TM_ASSERT(c.model && c.world && c.map && c.index);
  for (std::size_t i : indices)
    if (i >= d.grid.targets.size()) throw InputError("indices", "index " + std::to_string(i) + " is off the grid");
  std::vector<ojson> rows(indices.size());
  if (indices.empty()) return rows;
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), indices.size()));
  // One stop for the caller's request and for a worker's failure.
  std::stop_source stop;
  std::stop_callback forward(options.stop, [&stop] { stop.request_stop(); });
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::size_t done = 0;
  std::exception_ptr failure;
  auto worker = [&] {
    try {
      ThrowPlanner planner(*c.world, *c.map, *c.index, c.limits);
      for (;;) {
        if (stop.stop_requested()) return;
        const std::size_t k = next.fetch_add(1);
        if (k >= indices.size()) return;
        rows[k] = sweep_row(c, planner, d, indices[k], stop.get_token());
        std::lock_guard lock(mutex);
        ++done;
        if (options.progress) options.progress(done, indices.size());
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      if (!failure) failure = std::current_exception();
      stop.request_stop();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (stop.stop_requested()) throw SimulationCancelled();
  return rows;
}

// ---- table ----

std::string sweep_csv_header() {
  std::string s;
  for (const std::string& k : sweep_columns()) s += (s.empty() ? "" : ",") + k;
  return s + "\n";
}

std::string sweep_csv_line(const ojson& row) {
  std::string s;
  bool first = true;
  for (const std::string& k : sweep_columns()) {
    if (!first) s += ',';
    first = false;
    const auto it = row.find(k);
    if (it == row.end() || it->is_null()) continue;
    const ojson& v = *it;
    if (v.is_number_float()) s += shortest(v.get<double>());
    else if (v.is_number() || v.is_boolean()) s += v.dump();
    else if (v.is_string()) {
      const std::string& t = v.get_ref<const std::string&>();
      if (t.find_first_of(",\"\n\r") == std::string::npos) {
        s += t;
      } else {  // RFC 4180: quoted, quotes doubled
        s += '"';
        for (char ch : t) s += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        s += '"';
      }
    } else {
      s += v.dump();
    }
  }
  return s + "\n";
}

std::string sweep_jsonl_line(const ojson& row) { return row.dump() + "\n"; }

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

ojson stats_of(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  return {{"count", v.size()},
          {"min", *std::min_element(v.begin(), v.end())},
          {"median", median_of(v)},
          {"max", *std::max_element(v.begin(), v.end())}};
}

std::vector<double> column(const std::vector<ojson>& rows, const std::string& key) {
  std::vector<double> out;
  for (const ojson& r : rows)
    if (r.contains(key) && r[key].is_number()) out.push_back(r[key].get<double>());
  return out;
}

}  // namespace

ojson sweep_summary(const SweepTable& t) {
  ojson s;
  s["format"] = kFormat;
  s["key"] = sweep_definition_key(t.definition);
  s["shard"] = t.shard ? ojson{{"index", t.shard->index}, {"count", t.shard->count}} : ojson(nullptr);
  s["targets"] = t.definition.value("targets", 0);
  s["rows"] = t.rows.size();
  ojson counts = {{"ok", 0}, {"release_impossible", 0}, {"no_candidate", 0}, {"executable", 0},
                  {"simulated", 0}, {"landed", 0}};
  ojson best = nullptr, farthest = nullptr;
  double farthest_d = -1.0;
  for (const ojson& r : t.rows) {
    const std::string status = r.value("status", "");
    if (counts.contains(status)) counts[status] = counts[status].get<int>() + 1;
    if (r.value("executable", false)) {
      counts["executable"] = counts["executable"].get<int>() + 1;
      const double ratio = r["limit_ratio"].get<double>();
      if (best.is_null() || ratio < best["limit_ratio"].get<double>())
        best = {{"index", r["index"]}, {"x", r["x"]}, {"y", r["y"]}, {"limit_ratio", ratio}};
      const double dist = std::hypot(r["x"].get<double>(), r["y"].get<double>());
      if (dist > farthest_d) {
        farthest_d = dist;
        farthest = {{"index", r["index"]}, {"x", r["x"]}, {"y", r["y"]}, {"distance", dist}};
      }
    }
    if (r.contains("sim_status") && !r["sim_status"].is_null()) {
      counts["simulated"] = counts["simulated"].get<int>() + 1;
      if (r["sim_status"] == "landed") counts["landed"] = counts["landed"].get<int>() + 1;
    }
  }
  s["counts"] = counts;
  s["limit_ratio"] = stats_of(column(t.rows, "limit_ratio"));
  s["sim_landing_error"] = stats_of(column(t.rows, "sim_landing_error"));
  s["mc_within"] = stats_of(column(t.rows, "mc_within"));
  s["mc_p90_error"] = stats_of(column(t.rows, "mc_p90_error"));
  s["best"] = best;  // the executable target with the lowest limit ratio
  s["farthest_executable"] = farthest;  // from the root origin, horizontally
  s["columns"] = sweep_columns();
  s["definition"] = t.definition;
  s["timing"] = t.timing;
  return s;
}

void write_sweep_table(const std::filesystem::path& dir, const SweepTable& t, const std::string& field) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(field, "cannot create the directory '" + dir.string() + "'" + (ec ? ": " + ec.message() : ""));
  std::string csv = sweep_csv_header(), jsonl;
  for (const ojson& r : t.rows) {
    csv += sweep_csv_line(r);
    jsonl += sweep_jsonl_line(r);
  }
  write_file_atomic(dir / "results.csv", csv, field);
  write_file_atomic(dir / "results.jsonl", jsonl, field);
  // Last: a directory with a summary holds a whole table.
  write_file_atomic(dir / "summary.json", sweep_summary(t).dump(2) + "\n", field);
}

SweepTable read_sweep_table(const std::filesystem::path& dir, const std::string& field) {
  const std::string where = "'" + dir.string() + "'";
  if (!std::filesystem::is_directory(dir)) throw InputError(field, where + " is not a directory");
  if (!std::filesystem::exists(dir / "summary.json"))
    throw InputError(field, where + " has no summary.json (not a finished sweep)");
  ojson summary;
  try {
    summary = ojson::parse(read_text(dir / "summary.json", field));
  } catch (const ojson::exception& e) {
    throw InputError(field, where + ": summary.json is not valid JSON: " + e.what());
  }
  if (!summary.is_object() || summary.value("format", "") != kFormat || !summary.contains("definition"))
    throw InputError(field, where + ": summary.json is not a " + std::string(kFormat) + " summary");
  SweepTable t;
  t.definition = summary["definition"];
  if (summary.value("key", "") != sweep_definition_key(t.definition))
    throw InputError(field, where + ": summary.json's key does not match its definition (edited?)");
  const ojson& shard = summary["shard"];
  if (shard.is_object()) {
    try {
      t.shard = SweepShard{shard.at("index").get<int>(), shard.at("count").get<int>()};
    } catch (const ojson::exception&) {
      throw InputError(field, where + ": summary.json's shard is malformed");
    }
    if (t.shard->count < 1 || t.shard->index < 0 || t.shard->index >= t.shard->count)
      throw InputError(field, where + ": summary.json's shard is malformed");
  }
  if (summary.contains("timing")) t.timing = summary["timing"];
  const auto total = t.definition.value("targets", std::size_t{0});
  const std::vector<std::size_t> expected = sweep_shard_indices(total, t.shard.value_or(SweepShard{}));
  const std::string jsonl = read_text(dir / "results.jsonl", field);
  std::size_t start = 0;
  while (start < jsonl.size()) {
    const auto end = jsonl.find('\n', start);
    if (end == std::string::npos) throw InputError(field, where + ": results.jsonl ends in a partial line");
    try {
      t.rows.push_back(ojson::parse(jsonl.substr(start, end - start)));
    } catch (const ojson::exception& e) {
      throw InputError(field, where + ": results.jsonl line " + std::to_string(t.rows.size() + 1) + ": " + e.what());
    }
    start = end + 1;
  }
  if (t.rows.size() != expected.size())
    throw InputError(field, where + ": results.jsonl has " + std::to_string(t.rows.size()) + " rows, its shard has " +
                                std::to_string(expected.size()) + " targets");
  for (std::size_t k = 0; k < t.rows.size(); ++k)
    if (!t.rows[k].is_object() || !t.rows[k].contains("index") || !t.rows[k]["index"].is_number_unsigned() ||
        t.rows[k]["index"].get<std::size_t>() != expected[k])
      throw InputError(field, where + ": results.jsonl row " + std::to_string(k + 1) + " is not target " +
                                  std::to_string(expected[k]) + " of the shard");
  std::string csv = sweep_csv_header();
  for (const ojson& r : t.rows) csv += sweep_csv_line(r);
  if (read_text(dir / "results.csv", field) != csv)
    throw InputError(field, where + ": results.csv is not the CSV of results.jsonl");
  return t;
}

SweepTable merge_sweep_tables(const std::vector<SweepTable>& shards, const std::string& field) {
  if (shards.empty()) throw InputError(field, "no shards to merge");
  const SweepTable& first = shards.front();
  for (std::size_t k = 0; k < shards.size(); ++k) {
    if (!shards[k].shard)
      throw InputError(field, "part " + std::to_string(k + 1) + " is a whole sweep, not a shard");
    const std::string diff = first_difference(first.definition, shards[k].definition, "");
    if (!diff.empty())
      throw InputError(field, "part " + std::to_string(k + 1) + " is a shard of another sweep (its definition differs at '" +
                                  diff + "')");
  }
  const int count = first.shard->count;
  std::vector<const SweepTable*> by_index(static_cast<std::size_t>(count), nullptr);
  for (const SweepTable& s : shards) {
    if (s.shard->count != count)
      throw InputError(field, "shards of different counts (" + std::to_string(count) + " and " +
                                  std::to_string(s.shard->count) + ")");
    auto& slot = by_index[static_cast<std::size_t>(s.shard->index)];
    if (slot != nullptr)
      throw InputError(field, "shard " + std::to_string(s.shard->index) + "/" + std::to_string(count) + " is given twice");
    slot = &s;
  }
  for (int i = 0; i < count; ++i)
    if (by_index[static_cast<std::size_t>(i)] == nullptr)
      throw InputError(field, "shard " + std::to_string(i) + "/" + std::to_string(count) + " is missing");
  SweepTable out;
  out.definition = first.definition;
  const auto total = first.definition.value("targets", std::size_t{0});
  out.rows.resize(total);
  std::vector<char> filled(total, 0);
  ojson timing = ojson::array();
  for (int i = 0; i < count; ++i) {
    const SweepTable& s = *by_index[static_cast<std::size_t>(i)];
    for (const ojson& r : s.rows) {
      const auto idx = r["index"].get<std::size_t>();
      if (idx >= total || filled[idx])
        throw InputError(field, "target " + std::to_string(idx) + " appears twice or is off the grid");
      filled[idx] = 1;
      out.rows[idx] = r;
    }
    timing.push_back(s.timing);
  }
  for (std::size_t idx = 0; idx < total; ++idx)
    if (!filled[idx]) throw InputError(field, "target " + std::to_string(idx) + " is in no shard");
  out.timing = {{"shards", timing}};
  return out;
}

}  // namespace throwmap
