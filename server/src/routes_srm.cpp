// Sparse reachable maps: build as a job, list, fetch metadata, points (float32 buffer,
// PLY, CSV) and cross-sections. Status, cancel, delete and events are the job routes.
// Artifacts of a built map: map.srm (the core file format), points.f32 (x y z float32
// per point, base frame, little-endian: served as is) and summary.json.
#include <bit>
#include <cstdio>
#include <limits>
#include <list>
#include <mutex>
#include <new>

#include "collision_entry.hpp"
#include "compress.hpp"
#include "json_util.hpp"
#include "lru_cache.hpp"
#include "srm_jobs.hpp"
#include "throwmap/chain.hpp"
#include "throwmap/server/app.hpp"
#include "throwmap/sparse_reachable_map.hpp"
#include "throwmap/srm_export.hpp"
#include "throwmap/srm_file.hpp"

namespace throwmap::server {

namespace {

constexpr const char* kKind = "srm";
// points.f32 and the slice buffer are the in-memory floats as is.
static_assert(std::endian::native == std::endian::little, "the float32 buffers are little-endian");

// The world's own check, plus the job's stop token: throwing from a sampler thread is
// the sampler's error path (it joins every thread and rethrows), so cancelling never
// leaves a thread behind.
class CancellableChecker final : public SrmChecker {
 public:
  CancellableChecker(const CollisionWorld& world, std::stop_token stop)
      : world_(world), scratch_(world), stop_(std::move(stop)) {}
  bool is_free(const VecX& q) override {
    if (stop_.stop_requested()) throw JobCancelled{};
    return world_.is_free(q, scratch_);
  }
  const KinematicsData* kinematics() const override { return &scratch_.kinematics(); }

 private:
  const CollisionWorld& world_;
  CollisionScratch scratch_;
  std::stop_token stop_;
};

SrmRequest decode_srm_request(const nlohmann::json& body, const App& app) {
  reject_unknown_fields(body, {"chain_base", "chain_tip", "p_TE", "active_joints", "static_values", "samples", "seed",
                               "mode"});
  SrmRequest r;
  r.chain_base = get_string(body, "chain_base");
  r.chain_tip = get_string(body, "chain_tip");
  r.p_TE = get_vec3(body, "p_TE", Vec3::Zero());
  if (const auto it = body.find("active_joints"); it != body.end() && !it->is_null()) {
    if (!it->is_array()) throw ApiError(400, "bad_request", "must be an array of joint names", "active_joints");
    for (const auto& n : *it) {
      if (!n.is_string()) throw ApiError(400, "bad_request", "must be an array of joint names", "active_joints");
      r.active_joints.push_back(n.get<std::string>());
    }
  }
  if (const auto it = body.find("static_values"); it != body.end() && !it->is_null()) {
    if (!it->is_object()) throw ApiError(400, "bad_request", "must be an object {joint: value}", "static_values");
    for (const auto& [name, v] : it->items()) r.static_values[name] = get_number(*it, name);
  }
  r.samples = static_cast<std::uint64_t>(
      get_integer(body, "samples", 1, static_cast<long long>(app.config().max_srm_samples)));
  r.seed = static_cast<std::uint64_t>(get_integer(body, "seed", 0, std::numeric_limits<long long>::max(), 0));
  // A joint outside base -> tip would be accepted and sampled as a constant: a
  // degenerate map. Refused here, naming the joint.
  if (!r.active_joints.empty()) {
    const Model& m = app.model();
    const Chain chain = make_chain(m, r.chain_base, r.chain_tip);  // InputError (422) on unknown links
    for (std::size_t i = 0; i < r.active_joints.size(); ++i) {
      const std::string& name = r.active_joints[i];
      bool in_chain = false;
      for (int j : chain.joints) in_chain = in_chain || m.joints[static_cast<std::size_t>(j)].name == name;
      if (!in_chain)
        throw ApiError(422, "invalid_value",
                       "'" + name + "' is not a joint of the chain " + r.chain_base + " -> " + r.chain_tip,
                       "active_joints[" + std::to_string(i) + "]");
    }
  }
  return r;
}

// Maps and point buffers of the last maps served, so PLY, CSV, slices and downloads do
// not re-read the files (the buffer goes out without a copy: Response::shared).
std::shared_ptr<const SparseReachableMap> cached_map(LruCache<SparseReachableMap>& cache, JobManager& jobs,
                                                     const std::string& id) {
  return cache.get(id, [&] {
    const auto path = jobs.artifact(id, "map.srm");
    if (!path) throw ApiError(404, "not_found", "the map file of '" + id + "' is missing", "id");
    return load_stored_map(*path, id);
  });
}

std::shared_ptr<const std::string> cached_points(LruCache<std::string>& cache, JobManager& jobs, const std::string& id) {
  return cache.get(id, [&] {
    const auto path = jobs.artifact(id, "points.f32");
    if (!path) throw ApiError(404, "not_found", "the points of '" + id + "' are missing", "id");
    auto bytes = std::make_shared<const std::string>(read_file_bytes(*path));
    // The job recorded how many points it wrote: a torn or truncated file is not served.
    const auto info = jobs.get(id);
    const auto want = info && info->result.is_object() ? info->result.value("points", std::uint64_t{0}) : 0;
    if (bytes->size() % 12 != 0 || (want > 0 && bytes->size() != want * 12))
      throw data_corrupt("the points of map '" + id + "' do not read back (" + std::to_string(bytes->size()) +
                         " bytes for " + std::to_string(want) + " points)");
    return bytes;
  });
}

// The job behind /api/srm/{id}: 404 unless it is an SRM job, 409 unless it is built.
JobInfo require_map(App& app, const Request& req, bool built) {
  auto info = app.jobs().get(req.param("id"));
  if (!info || info->kind != kKind) throw ApiError(404, "not_found", "no map '" + req.param("id") + "'", "id");
  if (built && info->state != JobState::kDone)
    throw ApiError(409, "conflict", std::string("the map is not built (job ") + to_string(info->state) + ")", "id");
  return *info;
}

nlohmann::json map_json(const JobInfo& info) {
  nlohmann::json j = info.to_json(true);
  const std::string base = "/api/srm/" + info.id;
  j["links"] = {{"job", "/api/jobs/" + info.id},     {"events", "/api/jobs/" + info.id + "/events"},
                {"points", base + "/points"},        {"ply", base + "/points.ply"},
                {"csv", base + "/points.csv"},       {"slice", base + "/slice"}};
  return j;
}

// points.csv in pieces of kRows rows, each formatted by core's srm_csv (the header row
// only in the first), so the bytes are those of srm_csv(map) without holding them all.
class CsvSource final : public BodySource {
 public:
  explicit CsvSource(std::shared_ptr<const SparseReachableMap> map) : map_(std::move(map)) {}
  bool next(std::string& out) override {
    constexpr std::size_t kRows = 16384;
    const std::size_t n = std::min(kRows, map_->size() - next_);
    std::vector<std::uint32_t> rows(n);
    for (std::size_t i = 0; i < n; ++i) rows[i] = static_cast<std::uint32_t>(next_ + i);
    std::string piece = srm_csv(*map_, &rows);
    if (next_ > 0) piece.erase(0, piece.find('\n') + 1);
    out += piece;
    next_ += n;
    return next_ < map_->size();
  }

 private:
  std::shared_ptr<const SparseReachableMap> map_;
  std::size_t next_ = 0;
};

// points.csv of a map not in memory: read from its file a piece at a time (SrmFileReader
// checked the whole file when it opened), so each slow reader holds one piece, not the map.
class CsvFileSource final : public BodySource {
 public:
  explicit CsvFileSource(std::unique_ptr<SrmFileReader> reader) : reader_(std::move(reader)) {}
  bool next(std::string& out) override {
    constexpr std::uint64_t kRows = 16384;
    const SparseReachableMap piece = reader_->rows(next_, kRows);
    std::string text = srm_csv(piece);
    if (next_ > 0) text.erase(0, text.find('\n') + 1);
    out += text;
    next_ += piece.size();
    return next_ < reader_->size();
  }

 private:
  std::unique_ptr<SrmFileReader> reader_;
  std::uint64_t next_ = 0;
};

std::unique_ptr<SrmFileReader> open_stored_map(JobManager& jobs, const std::string& id) {
  const auto path = jobs.artifact(id, "map.srm");
  if (!path) throw ApiError(404, "not_found", "the map file of '" + id + "' is missing", "id");
  try {
    return std::make_unique<SrmFileReader>(*path);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "throwmap-server: map %s does not read back: %s\n", id.c_str(), e.what());
    throw data_corrupt("the map file of '" + id + "' does not read back");
  }
}

// points.ply in pieces: core's header, then kRows vertices at a time, coloured over the
// range of the whole measure (computed once per map and colour, shared by the readers).
class PlySource final : public BodySource {
 public:
  PlySource(std::shared_ptr<const SparseReachableMap> map, std::shared_ptr<const std::vector<float>> values)
      : map_(std::move(map)), values_(std::move(values)), range_(srm_ply_range(*values_)) {}
  bool next(std::string& out) override {
    constexpr std::size_t kRows = 65536;  // 19 bytes each: ~1.2 MB per piece
    if (!header_sent_) {
      out += srm_ply_header(*map_);
      header_sent_ = true;
    }
    const std::size_t end = std::min(map_->size(), next_ + kRows);
    srm_ply_vertices(*map_, *values_, range_, next_, end, out);
    next_ = end;
    return next_ < map_->size();
  }

 private:
  std::shared_ptr<const SparseReachableMap> map_;
  std::shared_ptr<const std::vector<float>> values_;
  SrmPlyRange range_;
  bool header_sent_ = false;
  std::size_t next_ = 0;
};

int axis_from_query(const Request& req) {
  const std::string a = req.query_value("axis").value_or("z");
  if (a == "x" || a == "0") return 0;
  if (a == "y" || a == "1") return 1;
  if (a == "z" || a == "2") return 2;
  throw ApiError(422, "invalid_value", "must be x, y or z", "axis");
}

}  // namespace

std::shared_ptr<const SparseReachableMap> load_stored_map(const std::filesystem::path& path, const std::string& id) {
  try {
    return std::make_shared<const SparseReachableMap>(load_srm(path));
  } catch (const StorageError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;  // a big map and too little memory: not a damaged file
  } catch (const std::exception& e) {
    // InputError from the reader names the path as its field: log it, do not send it.
    std::fprintf(stderr, "throwmap-server: map %s does not read back: %s\n", id.c_str(), e.what());
    throw data_corrupt("the map file of '" + id + "' does not read back");
  }
}

std::string submit_srm_job(App& app, const SrmRequest& request, const std::string& mode, nlohmann::json params_in) {
  auto& entry = app.collision(mode);
  const SrmHeader header = make_srm_header(*entry.world, request);  // InputError -> 422 before queuing
  nlohmann::json params = std::move(params_in);
  params["mode"] = entry.mode;
  const CollisionWorld* world = entry.world.get();
  const Model* model = &app.model();
  const int threads = app.config().srm_threads;
  ComputeBudget* budget = &app.compute();
  const std::string id = app.jobs().submit(kKind, params, [world, model, header, threads, budget](JobContext& ctx) {
    ctx.progress(0.0, "sampling");
    const std::stop_token stop = ctx.stop_token();
    // The sampler's threads come from the process's budget, held while it samples
    // (the map does not depend on the count).
    ComputeBudget::Lease lease = budget->acquire(threads);
    SrmBuildOptions options;
    options.threads = lease.threads();
    options.progress = [&ctx](std::uint64_t done, std::uint64_t total) {
      ctx.progress(0.95 * static_cast<double>(done) / static_cast<double>(total ? total : 1), "sampling");
    };
    SrmStats stats;
    const SparseReachableMap map = build_srm(
        *model, header, [world, stop] { return std::make_unique<CancellableChecker>(*world, stop); }, options,
        &stats);
    ctx.throw_if_cancelled();
    ctx.progress(0.95, "writing");
    ctx.write_artifact("map.srm", serialize_srm(map));
    ctx.write_artifact("points.f32", std::string_view(reinterpret_cast<const char*>(map.p_BE.data()),
                                                      map.p_BE.size() * sizeof(float)));
    const std::string summary = srm_summary_json(map);
    ctx.write_artifact("summary.json", summary);
    return nlohmann::json{{"points", map.size()},
                          {"tried", stats.tried},
                          {"kept", stats.kept},
                          {"rejected_collision", stats.rejected_collision},
                          {"seconds", stats.seconds},
                          {"threads", stats.threads},
                          {"request_key", hex16(map.header.request_key())},
                          {"summary", nlohmann::json::parse(summary)}};
  });
  return id;
}

void add_srm_routes(App& app, Router& r) {
  auto cache = std::make_shared<LruCache<SparseReachableMap>>(2);
  auto points = std::make_shared<LruCache<std::string>>(2);
  auto points_gz = std::make_shared<LruCache<std::string>>(2);
  auto measures = std::make_shared<LruCache<std::vector<float>>>(2);  // PLY colours, per map and measure

  r.add(Method::kPost, "/api/srm", "Start building a sparse reachable map (a job; returns its id at once)",
        [&app](Request& req) {
          const auto body = parse_json_body(req, app.config().decode);
          const SrmRequest request = decode_srm_request(body, app);
          const std::string id = submit_srm_job(app, request, get_string(body, "mode", std::string("proxy")), body);
          return Response::json(map_json(*app.jobs().get(id)), 202);
        });

  r.add(Method::kGet, "/api/srm", "Sparse reachable maps (built, building and failed), newest first",
        [&app](Request&) {
          nlohmann::json maps = nlohmann::json::array();
          for (const auto& j : app.jobs().list(kKind)) maps.push_back(j.to_json(false));
          return Response::json({{"maps", std::move(maps)}});
        });

  r.add(Method::kGet, "/api/srm/{id}", "One map: its job state and, once built, counts, extents and request",
        [&app](Request& req) { return Response::json(map_json(require_map(app, req, false))); });

  r.add(Method::kDelete, "/api/srm/{id}", "Delete a map (409 while it builds: cancel first)",
        [&app, points, points_gz, cache, measures](Request& req) {
          require_map(app, req, false);
          app.jobs().remove(req.param("id"));
          points->forget(req.param("id"));
          points_gz->forget(req.param("id"));
          cache->forget(req.param("id"));
          for (const char* c : {"manipulability", "joint_margin"}) measures->forget(req.param("id") + ":" + c);
          return Response::bytes({}, "application/json", 204);
        });

  r.add(Method::kGet, "/api/srm/{id}/points", "The map's points: float32 x y z per point, base frame, little-endian",
        [&app, points, points_gz](Request& req) {
          const JobInfo info = require_map(app, req, true);
          auto plain = cached_points(*points, app.jobs(), info.id);
          Response res = Response::shared(plain, "application/octet-stream");
          res.headers.emplace_back("X-Point-Count", std::to_string(plain->size() / 12));
          res.headers.emplace_back("X-Uncompressed-Length", std::to_string(plain->size()));
          if (accepts_gzip(req.accept_encoding))
            use_gzip(res, points_gz->get(info.id, [&] { return std::make_shared<const std::string>(gzip_compress(*plain)); }));
          add_vary_accept_encoding(res);
          res.headers.emplace_back("Cache-Control", "private, max-age=31536000, immutable");  // a map never changes
          return res;
        });

  r.add(Method::kGet, "/api/srm/{id}/points.ply", "The map as a binary PLY point cloud coloured by a measure",
        [&app, cache, measures](Request& req) {
          const JobInfo info = require_map(app, req, true);
          const SrmColor color = srm_color_from_string(req.query_value("color").value_or("manipulability"));
          const auto map = cached_map(*cache, app.jobs(), info.id);
          const auto values = measures->get(info.id + ":" + to_string(color), [&] {
            const ComputeBudget::Lease lease = app.compute().acquire(app.config().srm_threads);
            return std::make_shared<const std::vector<float>>(srm_measure(app.model(), *map, color, lease.threads()));
          });
          Response res = Response::bytes({}, "application/octet-stream");
          res.stream = std::make_shared<PlySource>(map, values);  // written as it is sent: 5M points are ~95 MB
          res.headers.emplace_back("Content-Disposition", "attachment; filename=\"srm-" + info.id + ".ply\"");
          return res;
        });

  r.add(Method::kGet, "/api/srm/{id}/points.csv", "The map as CSV: x, y, z and the active joint values",
        [&app, cache](Request& req) {
          const JobInfo info = require_map(app, req, true);
          Response res = Response::bytes({}, "text/csv; charset=utf-8");
          // Written as it is sent (5M rows are ~460 MB): from the decoded map when a plan,
          // slice or PLY has it in memory, else from the file, without decoding it all.
          if (const auto map = cache->find(info.id))
            res.stream = std::make_shared<CsvSource>(map);
          else
            res.stream = std::make_shared<CsvFileSource>(open_stored_map(app.jobs(), info.id));
          res.headers.emplace_back("Content-Disposition", "attachment; filename=\"srm-" + info.id + ".csv\"");
          return res;
        });

  r.add(Method::kGet, "/api/srm/{id}/slice", "Cross-section: the points whose axis coordinate lies in [min, max]",
        [&app, cache](Request& req) {
          const JobInfo info = require_map(app, req, true);
          const int axis = axis_from_query(req);
          const auto lo = query_number(req, "min");
          const auto hi = query_number(req, "max");
          if (!lo) throw ApiError(400, "bad_request", "missing required number", "min");
          if (!hi) throw ApiError(400, "bad_request", "missing required number", "max");
          if (*lo > *hi) throw ApiError(422, "invalid_value", "must not exceed max", "min");
          const std::string format = req.query_value("format").value_or("json");
          if (format != "json" && format != "f32") throw ApiError(422, "invalid_value", "must be json or f32", "format");
          const auto map = cached_map(*cache, app.jobs(), info.id);
          const auto indices = srm_slice(*map, axis, *lo, *hi);
          if (format == "f32") {
            std::string buf;
            buf.reserve(indices.size() * 12);
            for (const auto i : indices)
              buf.append(reinterpret_cast<const char*>(map->p_BE.data() + 3 * static_cast<std::size_t>(i)), 12);
            Response res = Response::bytes(std::move(buf), "application/octet-stream");
            res.headers.emplace_back("X-Point-Count", std::to_string(indices.size()));
            return res;
          }
          if (indices.size() > app.config().max_slice_points)
            throw ApiError(413, "too_large",
                           "the slice has " + std::to_string(indices.size()) + " points; JSON is capped at " +
                               std::to_string(app.config().max_slice_points) + " (narrow it or use format=f32)");
          return Response::bytes(srm_slice_json(*map, axis, *lo, *hi, indices), "application/json");
        });
}

}  // namespace throwmap::server
