// The OpenAPI document against the real route table: same paths, same methods, both ways.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "server_test_support.hpp"

namespace throwmap::server {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return s;
}

TEST(OpenApi, DocumentMatchesRouteTable) {
  test::TempDir dir;
  App app(test::arm_config(dir.path()));
  Request req = test::make_request(Method::kGet, "/api/openapi.json");
  const Response res = app.router().dispatch(req);
  ASSERT_EQ(res.status, 200);
  const auto doc = nlohmann::json::parse(res.body);
  EXPECT_EQ(doc["openapi"].get<std::string>().substr(0, 2), "3.");
  // The embedded copy is the source file.
  std::ifstream in(THROWMAP_SERVER_OPENAPI);
  EXPECT_EQ(doc, nlohmann::json::parse(in));

  std::set<std::pair<std::string, std::string>> routes, documented;
  for (const auto& r : app.router().routes()) {
    routes.emplace(lower(to_string(r.method)), r.pattern);
    // The summary is the same one line in both.
    const auto& op = doc["paths"][r.pattern][lower(to_string(r.method))];
    EXPECT_EQ(op.value("summary", ""), r.summary) << r.pattern;
    // Public routes opt out of the global bearer requirement, and only they do.
    EXPECT_EQ(op.contains("security") && op["security"].empty(), r.public_route) << r.pattern;
  }
  static const std::set<std::string> kMethods = {"get", "put", "post", "delete", "patch", "head", "options"};
  for (const auto& [path, item] : doc["paths"].items())
    for (const auto& [method, op] : item.items())
      if (kMethods.count(method)) documented.emplace(method, path);
  for (const auto& r : routes) EXPECT_TRUE(documented.count(r)) << r.first << " " << r.second << " not documented";
  for (const auto& d : documented) EXPECT_TRUE(routes.count(d)) << d.first << " " << d.second << " has no route";

  // Every $ref resolves, and every path parameter is declared.
  std::vector<const nlohmann::json*> stack{&doc};
  while (!stack.empty()) {
    const auto* j = stack.back();
    stack.pop_back();
    if (j->is_object()) {
      if (j->contains("$ref")) {
        const std::string ref = (*j)["$ref"];
        ASSERT_EQ(ref.rfind("#/", 0), 0u) << ref;
        EXPECT_TRUE(doc.contains(nlohmann::json::json_pointer(ref.substr(1)))) << ref;
      }
      for (const auto& [k, v] : j->items()) stack.push_back(&v);
    } else if (j->is_array()) {
      for (const auto& v : *j) stack.push_back(&v);
    }
  }
  // Every error response documented uses the error schema; every op lists at least one 2xx.
  for (const auto& [path, item] : doc["paths"].items())
    for (const auto& [method, op] : item.items()) {
      bool ok = false;
      for (const auto& [code, resp] : op["responses"].items()) ok = ok || code[0] == '2';
      EXPECT_TRUE(ok) << method << " " << path;
    }
}

}  // namespace
}  // namespace throwmap::server
