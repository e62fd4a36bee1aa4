// Route table and dispatch: method + path pattern ("/api/jobs/{id}") -> handler.
// Dispatch turns every exception into a JSON error response, so no request can take
// the server down: ApiError keeps its status, InputError from core is a 422, anything
// else is a 500 (a bug, logged).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "throwmap/server/http_types.hpp"

namespace throwmap::server {

using Handler = std::function<Response(Request&)>;

struct Route {
  Method method = Method::kGet;
  std::string pattern;  // literal segments and {name} captures
  std::string summary;  // one line, mirrored in the OpenAPI file
  Handler handler;
  bool public_route = false;  // reachable without the bearer token
  // The token may come as ?access_token=: only where a browser cannot send headers
  // (EventSource streams, <a href> downloads, <img src>); elsewhere it would end up in
  // logs and history for nothing, so it is refused there.
  bool query_token = false;
  // Slow (plans, renders, exports, file reads): the session runs it on the worker pool,
  // never on an I/O thread.
  bool worker = false;
};

class Router {
 public:
  // Returns the new route so its flags can be set (`r.add(...).worker = true`); valid
  // until the next add().
  Route& add(Method method, std::string pattern, std::string summary, Handler handler, bool public_route = false);
  const std::vector<Route>& routes() const { return routes_; }
  // The route registered for (method, pattern), nullptr when none.
  Route* route(Method method, std::string_view pattern);

  // Decodes the target, finds the route (404 / 405 with Allow), checks the bearer token
  // when `token` is non-empty, and runs the handler. HEAD runs the GET handler (the
  // session drops the body). Never throws.
  Response dispatch(Request& req, const std::string& token = {}) const;

  // Fallback for paths no route matches (static files); 404 when unset.
  void set_fallback(Handler handler) { fallback_ = std::move(handler); }

  // The route `req` would run (nullptr: none, the fallback, or an undecodable target).
  // Fills req.path and req.query. Never throws.
  const Route* find(Request& req) const;
  // True when dispatch(req) should run on the worker pool (Route::worker, static files).
  bool runs_on_worker(Request& req) const;

  // Runs `fn` with dispatch's exception mapping (for work a deferred response starts).
  Response guarded(const std::function<Response()>& fn, const Request& req) const;

  // Called with every storage failure a handler throws (the app's health records it).
  void set_storage_observer(std::function<void(const std::exception&)> f) { storage_observer_ = std::move(f); }

 private:
  struct Compiled {
    std::vector<std::string> segments;  // "{x}" marks a capture
  };
  Response dispatch_unguarded(Request& req, const std::string& token) const;
  bool match(const Compiled& c, const std::vector<std::string_view>& segs, Request& req) const;
  std::vector<Route> routes_;
  std::vector<Compiled> compiled_;
  Handler fallback_;
  std::function<void(const std::exception&)> storage_observer_;
};

// Constant-time comparison of a presented token with the expected one.
bool token_matches(std::string_view presented, std::string_view expected);

}  // namespace throwmap::server
