#include "throwmap/server/decode.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>

namespace throwmap::server {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

ApiError bad_request(const std::string& detail, const std::string& field = {}) {
  return ApiError(400, "bad_request", detail, field);
}

ApiError invalid_value(const std::string& detail, const std::string& field) {
  return ApiError(422, "invalid_value", detail, field);
}

// Array lengths and string sizes, walked iteratively (depth is already bounded).
void check_sizes(const nlohmann::json& root, const DecodeLimits& limits) {
  std::vector<const nlohmann::json*> stack{&root};
  while (!stack.empty()) {
    const nlohmann::json* j = stack.back();
    stack.pop_back();
    if (j->is_array()) {
      if (j->size() > limits.max_array_length)
        throw ApiError(413, "too_large",
                       "an array has " + std::to_string(j->size()) + " elements; the limit is " +
                           std::to_string(limits.max_array_length));
      for (const auto& e : *j) stack.push_back(&e);
    } else if (j->is_object()) {
      for (const auto& [k, v] : j->items()) {
        if (k.size() > limits.max_string_length) throw ApiError(413, "too_large", "an object key is too long");
        stack.push_back(&v);
      }
    } else if (j->is_string() && j->get_ref<const std::string&>().size() > limits.max_string_length) {
      throw ApiError(413, "too_large",
                     "a string is longer than " + std::to_string(limits.max_string_length) + " bytes");
    }
  }
}

const nlohmann::json* find_field(const nlohmann::json& obj, const std::string& field) {
  const auto it = obj.find(field);
  return (it == obj.end() || it->is_null()) ? nullptr : &*it;
}

}  // namespace

std::optional<std::string> percent_decode(std::string_view s, bool plus_as_space) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == '%') {
      if (i + 2 >= s.size()) return std::nullopt;
      const int hi = hex_value(s[i + 1]);
      const int lo = hex_value(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (c == '+' && plus_as_space) {
      c = ' ';
    }
    if (c == '\0') return std::nullopt;
    out.push_back(c);
  }
  return out;
}

void split_target(std::string_view target, std::string& path, std::map<std::string, std::string, std::less<>>& query) {
  if (target.empty() || target.front() != '/') throw bad_request("the request target must be an absolute path");
  const std::size_t qpos = target.find('?');
  std::string_view raw_path = target.substr(0, qpos);
  const std::size_t hash = raw_path.find('#');
  if (hash != std::string_view::npos) raw_path = raw_path.substr(0, hash);
  auto decoded = percent_decode(raw_path, false);
  if (!decoded) throw bad_request("the request path has a broken percent escape");
  path = std::move(*decoded);
  query.clear();
  if (qpos == std::string_view::npos) return;
  std::string_view q = target.substr(qpos + 1);
  if (const std::size_t h = q.find('#'); h != std::string_view::npos) q = q.substr(0, h);
  std::size_t count = 0;
  while (!q.empty()) {
    const std::size_t amp = q.find('&');
    const std::string_view pair = q.substr(0, amp);
    q = amp == std::string_view::npos ? std::string_view{} : q.substr(amp + 1);
    if (pair.empty()) continue;
    if (++count > 64) throw bad_request("too many query parameters");
    const std::size_t eq = pair.find('=');
    auto key = percent_decode(pair.substr(0, eq), true);
    auto value = percent_decode(eq == std::string_view::npos ? std::string_view{} : pair.substr(eq + 1), true);
    if (!key || !value) throw bad_request("a query parameter has a broken percent escape");
    query[std::move(*key)] = std::move(*value);
  }
}

nlohmann::json parse_json_body(const Request& req, const DecodeLimits& limits) {
  if (req.body.empty()) throw bad_request("the request needs a JSON object body");
  {
    // Only application/json (any case, parameters such as charset allowed): a browser
    // sends text/plain, form types or none cross-site without asking (no CORS preflight),
    // so accepting those would let any page the user opens drive this server.
    std::string base(req.content_type.substr(0, req.content_type.find(';')));
    while (!base.empty() && (base.back() == ' ' || base.back() == '\t')) base.pop_back();
    std::size_t lead = 0;
    while (lead < base.size() && (base[lead] == ' ' || base[lead] == '\t')) ++lead;
    base.erase(0, lead);
    for (char& c : base) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    if (base != "application/json")
      throw ApiError(415, "unsupported_media_type",
                     req.content_type.empty()
                         ? "the body needs Content-Type: application/json (curl: -H 'Content-Type: application/json' or --json)"
                         : "the body must be application/json, not '" + req.content_type.substr(0, 100) + "'",
                     "Content-Type");
  }
  const std::size_t max_depth = limits.max_json_depth;
  nlohmann::json::parser_callback_t depth_guard = [max_depth](int depth, nlohmann::json::parse_event_t event,
                                                              nlohmann::json&) {
    if ((event == nlohmann::json::parse_event_t::object_start || event == nlohmann::json::parse_event_t::array_start) &&
        static_cast<std::size_t>(depth) >= max_depth)
      throw ApiError(400, "bad_request", "JSON nesting deeper than " + std::to_string(max_depth));
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(req.body, depth_guard);
  } catch (const nlohmann::json::parse_error& e) {
    throw bad_request(std::string("malformed JSON: ") + e.what());
  } catch (const nlohmann::json::out_of_range&) {
    // Valid JSON syntax (e.g. 1e999) whose value no double holds: an impossible value.
    throw ApiError(422, "invalid_value", "a number overflows a double (must be finite)");
  }
  if (!j.is_object()) throw bad_request("the body must be a JSON object");
  check_sizes(j, limits);
  return j;
}

double get_number(const nlohmann::json& obj, const std::string& field, std::optional<double> fallback) {
  const nlohmann::json* v = find_field(obj, field);
  if (!v) {
    if (fallback) return *fallback;
    throw bad_request("missing required number", field);
  }
  if (!v->is_number()) throw bad_request("must be a number", field);
  const double d = v->get<double>();
  if (!std::isfinite(d)) throw invalid_value("must be finite", field);
  return d;
}

double require_range(double v, double lo, double hi, const std::string& field) {
  if (!(v >= lo && v <= hi))
    throw invalid_value("must lie in [" + nlohmann::json(lo).dump() + ", " + nlohmann::json(hi).dump() + "]", field);
  return v;
}

std::string get_string(const nlohmann::json& obj, const std::string& field, std::optional<std::string> fallback) {
  const nlohmann::json* v = find_field(obj, field);
  if (!v) {
    if (fallback) return *fallback;
    throw bad_request("missing required string", field);
  }
  if (!v->is_string()) throw bad_request("must be a string", field);
  return v->get<std::string>();
}

bool get_bool(const nlohmann::json& obj, const std::string& field, std::optional<bool> fallback) {
  const nlohmann::json* v = find_field(obj, field);
  if (!v) {
    if (fallback) return *fallback;
    throw bad_request("missing required boolean", field);
  }
  if (!v->is_boolean()) throw bad_request("must be true or false", field);
  return v->get<bool>();
}

long long get_integer(const nlohmann::json& obj, const std::string& field, long long lo, long long hi,
                      std::optional<long long> fallback) {
  const nlohmann::json* v = find_field(obj, field);
  if (!v) {
    if (fallback) return *fallback;
    throw bad_request("missing required integer", field);
  }
  long long x = 0;
  if (v->is_number_integer()) {
    if (v->is_number_unsigned() && v->get<unsigned long long>() > static_cast<unsigned long long>(hi))
      throw invalid_value("must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", field);
    x = v->get<long long>();
  } else if (v->is_number_float()) {
    const double d = v->get<double>();
    if (!std::isfinite(d)) throw invalid_value("must be finite", field);
    if (std::trunc(d) != d) throw bad_request("must be an integer", field);
    if (d < static_cast<double>(lo) || d > static_cast<double>(hi))
      throw invalid_value("must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", field);
    x = static_cast<long long>(d);
  } else {
    throw bad_request("must be an integer", field);
  }
  if (x < lo || x > hi)
    throw invalid_value("must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", field);
  return x;
}

long long query_integer(const Request& req, const std::string& name, long long lo, long long hi, long long fallback) {
  const auto v = req.query_value(name);
  if (!v) return fallback;
  if (v->empty() || v->size() > 19) throw bad_request("must be an integer", name);
  long long x = 0;
  std::size_t i = 0;
  const bool negative = (*v)[0] == '-';
  if (negative) i = 1;
  if (i == v->size()) throw bad_request("must be an integer", name);
  for (; i < v->size(); ++i) {
    const char c = (*v)[i];
    if (c < '0' || c > '9') throw bad_request("must be an integer", name);
    x = x * 10 + (c - '0');
  }
  if (negative) x = -x;
  if (x < lo || x > hi)
    throw invalid_value("must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", name);
  return x;
}

void reject_unknown_fields(const nlohmann::json& obj, std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : obj.items()) {
    bool known = false;
    for (auto a : allowed) known = known || key == a;
    if (!known) throw bad_request("unknown field", key);
  }
}

Vec3 get_vec3(const nlohmann::json& obj, const std::string& field, std::optional<Vec3> fallback) {
  const nlohmann::json* v = find_field(obj, field);
  if (!v) {
    if (fallback) return *fallback;
    throw bad_request("missing required [x, y, z]", field);
  }
  if (!v->is_array() || v->size() != 3) throw bad_request("must be an array of three numbers", field);
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    const auto& e = (*v)[static_cast<std::size_t>(i)];
    const std::string f = field + "[" + std::to_string(i) + "]";
    if (!e.is_number()) throw bad_request("must be a number", f);
    out[i] = e.get<double>();
    if (!std::isfinite(out[i])) throw invalid_value("must be finite", f);
  }
  return out;
}

std::optional<double> query_number(const Request& req, const std::string& name) {
  const auto v = req.query_value(name);
  if (!v) return std::nullopt;
  if (v->empty() || v->size() > 64) throw bad_request("must be a number", name);
  char* end = nullptr;
  const double d = std::strtod(v->c_str(), &end);
  if (end != v->c_str() + v->size()) throw bad_request("must be a number", name);
  if (!std::isfinite(d)) throw invalid_value("must be finite", name);
  return d;
}

namespace {

double checked_joint_value(const nlohmann::json& v, const Joint& joint, const std::string& field) {
  if (!v.is_number()) throw bad_request("must be a number", field);
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw invalid_value("must be finite", field);
  constexpr double kTol = 1e-9;
  if (d < joint.lower - kTol || d > joint.upper + kTol)
    throw invalid_value("joint '" + joint.name + "' value " + nlohmann::json(d).dump() + " lies outside its limits [" +
                            nlohmann::json(joint.lower).dump() + ", " + nlohmann::json(joint.upper).dump() + "]",
                        field);
  return d;
}

}  // namespace

VecX decode_configuration(const nlohmann::json& obj, const std::string& field, const Model& model, const VecX* base) {
  const nlohmann::json* v = find_field(obj, field);
  if (!v) throw bad_request("missing joint configuration (array of " + std::to_string(model.nq()) +
                                " numbers or {joint: value})",
                            field);
  VecX q = base ? *base : model.zero_configuration();
  if (v->is_array()) {
    if (v->size() != static_cast<std::size_t>(model.nq()))
      throw invalid_value("has " + std::to_string(v->size()) + " values; the model has " + std::to_string(model.nq()) +
                              " movable joints",
                          field);
    for (int i = 0; i < model.nq(); ++i)
      q[i] = checked_joint_value((*v)[static_cast<std::size_t>(i)], model.q_joint(i),
                                 field + "[" + std::to_string(i) + "]");
    return q;
  }
  if (v->is_object()) {
    for (const auto& [name, value] : v->items()) {
      const std::string f = field + "." + name;
      const auto qi = model.find_q(name);
      if (!qi) throw invalid_value("no movable joint named '" + name + "'", f);
      q[*qi] = checked_joint_value(value, model.q_joint(*qi), f);
    }
    return q;
  }
  throw bad_request("must be an array of numbers or an object {joint: value}", field);
}

}  // namespace throwmap::server
