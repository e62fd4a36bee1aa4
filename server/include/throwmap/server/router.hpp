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
};

class Router {
 public:
  void add(Method method, std::string pattern, std::string summary, Handler handler, bool public_route = false);
  const std::vector<Route>& routes() const { return routes_; }

  // Decodes the target, finds the route (404 / 405 with Allow), checks the bearer token
  // when `token` is non-empty, and runs the handler. HEAD runs the GET handler (the
  // session drops the body). Never throws.
  Response dispatch(Request& req, const std::string& token = {}) const;

  // Fallback for paths no route matches (static files); 404 when unset.
  void set_fallback(Handler handler) { fallback_ = std::move(handler); }

 private:
  struct Compiled {
    std::vector<std::string> segments;  // "{x}" marks a capture
  };
  bool match(const Compiled& c, const std::vector<std::string_view>& segs, Request& req) const;
  std::vector<Route> routes_;
  std::vector<Compiled> compiled_;
  Handler fallback_;
};

// Constant-time comparison of a presented token with the expected one.
bool token_matches(std::string_view presented, std::string_view expected);

}  // namespace throwmap::server
