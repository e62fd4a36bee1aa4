// libFuzzer target for the request decoders: raw bytes through Beast's HTTP parser (with
// the server's limits), then the router on a test App (target splitting, percent
// decoding, JSON body decoding, configurations, plan requests, the static resolver). Any 500 or crash is
// a finding: bad input must always come back as a 4xx.
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "throwmap/error.hpp"
#include "throwmap/server/app.hpp"
#include "throwmap/server/decode.hpp"
#include "throwmap/server/static_files.hpp"
#include "throwmap/throw_plan_json.hpp"

namespace http = boost::beast::http;
using namespace throwmap::server;

namespace {

App& app() {
  static std::unique_ptr<App> a = [] {
    AppConfig c;
    c.model_path = THROWMAP_FUZZ_URDF;
    c.data_dir = std::filesystem::temp_directory_path() / ("throwmap-fuzz-" + std::to_string(::getpid()));
    c.static_dir = std::filesystem::path(THROWMAP_FUZZ_URDF).parent_path();
    c.max_srm_samples = 64;  // builds the fuzzer gets accepted stay tiny
    return std::make_unique<App>(c);
  }();
  return *a;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  // 1. The decoders directly, on the raw bytes.
  std::string path;
  std::map<std::string, std::string, std::less<>> query;
  try {
    split_target(bytes, path, query);
    (void)resolve_static_path(app().config().static_dir, path);
  } catch (const ApiError& e) {
    if (e.status() >= 500) std::abort();
  }
  (void)percent_decode(bytes, true);
  (void)mime_type(bytes);
  Request body_only;
  body_only.method = Method::kPost;
  body_only.target = "/api/robot/fk";
  body_only.body.assign(bytes);
  body_only.content_type = "application/json";
  if (app().router().dispatch(body_only).status >= 500) std::abort();
  body_only.target = "/api/robot/collision";
  if (app().router().dispatch(body_only).status >= 500) std::abort();
  body_only.target = "/api/srm";  // decode and validate only: samples above 64 are refused before queuing
  {
    Response r = app().router().dispatch(body_only);
    if (r.status >= 500) std::abort();
    if (r.status == 202) {
      // Cancel and delete what was accepted, so the store never fills and later inputs
      // keep reaching the decoders instead of the 429 path.
      const std::string id = nlohmann::json::parse(r.body)["id"];
      try {
        app().jobs().cancel(id);
      } catch (const ApiError&) {  // already ended: fine
      }
      (void)app().jobs().wait_for_end(id, std::chrono::seconds(10));
      try {
        app().jobs().remove(id);
      } catch (const ApiError&) {
        std::abort();  // still running 10 s after a cancel: a finding
      }
    }
  }

  // Plan and simulation bodies: the request decoder in core, then the routes (on the arm
  // a plan stops at its map: 404 / 422, never 5xx).
  {
    const auto j = nlohmann::json::parse(bytes, nullptr, false);
    if (!j.is_discarded()) {
      try {
        (void)throwmap::throw_request_from_json(j, app().model());
      } catch (const throwmap::InputError&) {
      }
    }
  }
  for (const char* target : {"/api/plans", "/api/simulations"}) {
    body_only.target = target;
    if (Response::settle(app().router().dispatch(body_only)).status >= 500) std::abort();
  }

  // 2. As a whole HTTP request through Beast's parser with the session's limits.
  http::request_parser<http::string_body> parser;
  parser.body_limit(1 << 20);
  parser.header_limit(16 << 10);
  parser.eager(true);
  boost::beast::error_code ec;
  parser.put(boost::asio::buffer(data, size), ec);
  if (ec || !parser.is_done()) return 0;
  auto& breq = parser.get();
  Request req;
  req.method = method_from_string(std::string_view(breq.method_string().data(), breq.method_string().size()));
  req.target.assign(breq.target().data(), breq.target().size());
  req.body = breq.body();
  if (auto it = breq.find(http::field::content_type); it != breq.end()) req.content_type = std::string(it->value());
  if (auto it = breq.find(http::field::authorization); it != breq.end()) req.authorization = std::string(it->value());
  if (req.method == Method::kPost && req.target.rfind("/api/srm", 0) == 0) return 0;  // no real builds from the fuzzer
  if (req.method == Method::kDelete) return 0;
  const Response r = Response::settle(app().router().dispatch(req));
  if (r.status >= 500) std::abort();
  if (r.status == 202 || r.status == 201) {  // a job or plan the raw request created: gone again
    const auto j = nlohmann::json::parse(r.payload(), nullptr, false);
    if (j.is_object() && j.contains("id") && j["id"].is_string()) {
      const std::string id = j["id"];
      try {
        app().jobs().cancel(id);
      } catch (const ApiError&) {
      }
      (void)app().jobs().wait_for_end(id, std::chrono::seconds(10));
      try {
        app().jobs().remove(id);
      } catch (const ApiError&) {
      }
      app().plans().remove(id);
    }
  }
  return 0;
}
