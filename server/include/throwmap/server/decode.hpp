// Request decoders: everything that turns client bytes into values goes through here,
// so the limits live in one place and the fuzzer has one surface to attack.
// Malformed input throws ApiError 400; well-formed but impossible values throw 422.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "throwmap/model.hpp"
#include "throwmap/server/http_types.hpp"

namespace throwmap::server {

struct DecodeLimits {
  std::size_t max_json_depth = 32;
  std::size_t max_array_length = 4096;  // any JSON array in a request body
  std::size_t max_string_length = 4096;
};

// `percent_decode("a%2Fb") == "a/b"`; nullopt on a broken escape or a decoded NUL.
// `plus_as_space` for query strings (application/x-www-form-urlencoded).
std::optional<std::string> percent_decode(std::string_view s, bool plus_as_space);

// Splits a request target into a decoded path and query map (last value wins).
// Throws ApiError 400 on a target that is not origin-form or does not decode.
void split_target(std::string_view target, std::string& path, std::map<std::string, std::string, std::less<>>& query);

// Parses a request body as a JSON object within the limits (400 otherwise; 415 unless
// the content type is application/json).
nlohmann::json parse_json_body(const Request& req, const DecodeLimits& limits);

// Field accessors over a decoded object. `field` is the name reported back to the
// client ("q[3]", "mode"). Missing required fields and wrong types are 400; values
// that are well-typed but impossible (non-finite, out of range) are 422.
double get_number(const nlohmann::json& obj, const std::string& field, std::optional<double> fallback = std::nullopt);
double require_range(double v, double lo, double hi, const std::string& field);
std::string get_string(const nlohmann::json& obj, const std::string& field,
                       std::optional<std::string> fallback = std::nullopt);
bool get_bool(const nlohmann::json& obj, const std::string& field, std::optional<bool> fallback = std::nullopt);
// Integer in [lo, hi]; 400 for a non-integer, 422 when outside the range.
long long get_integer(const nlohmann::json& obj, const std::string& field, long long lo, long long hi,
                      std::optional<long long> fallback = std::nullopt);
// Query parameter as an integer in [lo, hi] (400 when not an integer, 422 outside).
long long query_integer(const Request& req, const std::string& name, long long lo, long long hi, long long fallback);

// 400 when `obj` has a key outside `allowed` (catches typos such as "sample" for "samples").
void reject_unknown_fields(const nlohmann::json& obj, std::initializer_list<std::string_view> allowed);
// Three finite numbers [x, y, z].
Vec3 get_vec3(const nlohmann::json& obj, const std::string& field, std::optional<Vec3> fallback = std::nullopt);
// Query parameter as a finite number (400 when not a number, 422 when not finite).
std::optional<double> query_number(const Request& req, const std::string& name);

// A joint configuration from `obj[field]`: either an array of model.nq() numbers in q
// order, or an object {joint name: value} where unlisted joints take `base` (the zero
// configuration when null). Values must be finite and within the joint limits (422).
VecX decode_configuration(const nlohmann::json& obj, const std::string& field, const Model& model,
                          const VecX* base = nullptr);

}  // namespace throwmap::server
