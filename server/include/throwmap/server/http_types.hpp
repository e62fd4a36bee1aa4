// Transport-free HTTP request and response: handlers are pure functions Request -> Response,
// so the router is testable without sockets and the Beast session only copies fields.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace throwmap::server {

enum class Method { kGet, kHead, kPost, kPut, kDelete, kPatch, kOptions, kOther };
const char* to_string(Method m);
Method method_from_string(std::string_view s);

struct Request {
  Method method = Method::kGet;
  std::string target;  // raw request target: path plus optional ?query
  std::string body;
  // The few headers handlers look at (the session copies only these).
  std::string authorization;
  std::string content_type;
  std::string if_none_match;
  // Browser-safety checks (server.cpp): where the request says it is going and came from.
  std::string host;
  std::string origin;
  std::string sec_fetch_site;
  std::string sec_fetch_mode;
  std::string accept_encoding;  // gzip for the large binary answers (compress.hpp)

  // Filled by the router: decoded path, query parameters and {name} captures.
  std::string path;
  std::map<std::string, std::string, std::less<>> query;
  std::map<std::string, std::string, std::less<>> params;

  const std::string& param(std::string_view name) const;
  // Query parameter or nullopt.
  std::optional<std::string> query_value(std::string_view name) const;
};

// A long-lived text/event-stream body. The session calls poll() every poll_interval and
// writes what it returns; it closes the connection once `done` is set.
class EventSource {
 public:
  struct Chunk {
    std::string text;   // zero or more complete SSE events
    bool done = false;  // last chunk
  };
  virtual ~EventSource() = default;
  virtual Chunk poll() = 0;
};

class Deferred;

// A body produced piece by piece while it is sent (chunked transfer encoding), so a large
// export needs one piece of memory per connection instead of the whole file. next() runs
// on the worker pool; it appends the next piece to `out` and returns false after the last.
class BodySource {
 public:
  virtual ~BodySource() = default;
  virtual bool next(std::string& out) = 0;
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // extra headers
  std::shared_ptr<EventSource> events;                       // set: an SSE stream instead of `body`
  // Set: sent instead of `body` without a copy (large cached buffers: meshes, SRM points).
  std::shared_ptr<const std::string> shared_body;
  // Set: not ready yet; the session polls it (see Deferred). settle() blocks instead.
  std::shared_ptr<Deferred> deferred;
  // Set: the body, produced while it is sent (see BodySource); settle() collects it.
  std::shared_ptr<BodySource> stream;
  // Set: the answer is what this returns, run on the worker pool (slow work a deferred
  // response can start once what it waited for is there).
  std::function<Response()> on_worker;

  // The bytes that go out, whichever member holds them.
  const std::string& payload() const { return shared_body ? *shared_body : body; }

  static Response json(const nlohmann::json& j, int status = 200);
  static Response bytes(std::string data, std::string content_type, int status = 200);
  static Response shared(std::shared_ptr<const std::string> data, std::string content_type, int status = 200);

  // The final response of a deferred one, waited for on this thread, with a streamed
  // body collected into `body` (tests, the fuzzer); a ready response is returned as is.
  static Response settle(Response r);
};

// A response that is not ready yet (a POST waiting up to wait_ms for its job): the
// session polls it on a timer instead of blocking an I/O thread. poll() returns the
// response once it can be sent; with `final` set (the session's own deadline) it must.
class Deferred {
 public:
  virtual ~Deferred() = default;
  virtual std::optional<Response> poll(bool final) = 0;
};

// A handled failure that becomes {error, detail, field} with `status`. `error` is a
// short machine-readable code ("not_found", "invalid_value", ...).
class ApiError : public std::runtime_error {
 public:
  ApiError(int status, std::string error, std::string detail, std::string field = {})
      : std::runtime_error(detail), status_(status), error_(std::move(error)), detail_(std::move(detail)),
        field_(std::move(field)) {}
  int status() const { return status_; }
  const std::string& error() const { return error_; }
  const std::string& detail() const { return detail_; }
  const std::string& field() const { return field_; }
  std::vector<std::pair<std::string, std::string>> headers;  // e.g. Allow, Retry-After

 private:
  int status_;
  std::string error_;
  std::string detail_;
  std::string field_;
};

Response error_response(int status, std::string_view error, std::string_view detail, std::string_view field = {});
Response error_response(const ApiError& e);

// Standard reason phrase for the status codes the server emits.
const char* status_reason(int status);

}  // namespace throwmap::server
