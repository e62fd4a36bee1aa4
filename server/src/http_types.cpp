#include "throwmap/server/http_types.hpp"

#include <thread>

namespace throwmap::server {

const char* to_string(Method m) {
  switch (m) {
    case Method::kGet: return "GET";
    case Method::kHead: return "HEAD";
    case Method::kPost: return "POST";
    case Method::kPut: return "PUT";
    case Method::kDelete: return "DELETE";
    case Method::kPatch: return "PATCH";
    case Method::kOptions: return "OPTIONS";
    case Method::kOther: return "OTHER";
  }
  return "OTHER";
}

Method method_from_string(std::string_view s) {
  if (s == "GET") return Method::kGet;
  if (s == "HEAD") return Method::kHead;
  if (s == "POST") return Method::kPost;
  if (s == "PUT") return Method::kPut;
  if (s == "DELETE") return Method::kDelete;
  if (s == "PATCH") return Method::kPatch;
  if (s == "OPTIONS") return Method::kOptions;
  return Method::kOther;
}

const std::string& Request::param(std::string_view name) const {
  static const std::string empty;
  const auto it = params.find(name);
  return it == params.end() ? empty : it->second;
}

std::optional<std::string> Request::query_value(std::string_view name) const {
  const auto it = query.find(name);
  if (it == query.end()) return std::nullopt;
  return it->second;
}

Response Response::json(const nlohmann::json& j, int status) {
  Response r;
  r.status = status;
  // Replace invalid UTF-8 (e.g. echoed client strings) instead of throwing.
  r.body = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return r;
}

Response Response::bytes(std::string data, std::string content_type, int status) {
  Response r;
  r.status = status;
  r.content_type = std::move(content_type);
  r.body = std::move(data);
  return r;
}

Response Response::shared(std::shared_ptr<const std::string> data, std::string content_type, int status) {
  Response r;
  r.status = status;
  r.content_type = std::move(content_type);
  r.shared_body = std::move(data);
  return r;
}

Response Response::settle(Response r) {
  if (r.on_worker) {
    const auto f = std::move(r.on_worker);
    return settle(f());
  }
  if (r.stream) {
    const auto src = std::move(r.stream);
    while (src->next(r.body)) {
    }
    return r;
  }
  if (!r.deferred) return r;
  const auto d = std::move(r.deferred);
  for (;;) {
    if (auto ready = d->poll(false)) return settle(std::move(*ready));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

Response error_response(int status, std::string_view error, std::string_view detail, std::string_view field) {
  nlohmann::json j = {{"error", error}, {"detail", detail}};
  j["field"] = field.empty() ? nlohmann::json(nullptr) : nlohmann::json(field);
  return Response::json(j, status);
}

Response error_response(const ApiError& e) {
  Response r = error_response(e.status(), e.error(), e.detail(), e.field());
  r.headers = e.headers;
  return r;
}

const char* status_reason(int status) {
  switch (status) {
    case 100: return "Continue";
    case 200: return "OK";
    case 201: return "Created";
    case 202: return "Accepted";
    case 204: return "No Content";
    case 304: return "Not Modified";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 409: return "Conflict";
    case 413: return "Payload Too Large";
    case 415: return "Unsupported Media Type";
    case 422: return "Unprocessable Content";
    case 429: return "Too Many Requests";
    case 431: return "Request Header Fields Too Large";
    case 507: return "Insufficient Storage";
    case 500: return "Internal Server Error";
    case 501: return "Not Implemented";
    case 503: return "Service Unavailable";
    default: return "";
  }
}

}  // namespace throwmap::server
