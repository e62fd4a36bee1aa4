// Static front end. Every path is checked twice: lexically (no dot segments, no hidden
// files) and after resolving symlinks (must stay inside the root).
#include "throwmap/server/static_files.hpp"

#include <sys/stat.h>

#include "compress.hpp"
#include "lru_cache.hpp"
#include "throwmap/server/app.hpp"

namespace fs = std::filesystem;

namespace throwmap::server {

std::optional<fs::path> resolve_static_path(const fs::path& root, std::string_view url_path) {
  if (root.empty() || url_path.empty() || url_path.front() != '/') return std::nullopt;
  if (url_path.size() > 1024) return std::nullopt;
  fs::path rel;
  std::size_t i = 1;
  while (i <= url_path.size()) {
    std::size_t j = url_path.find('/', i);
    if (j == std::string_view::npos) j = url_path.size();
    const std::string_view seg = url_path.substr(i, j - i);
    i = j + 1;
    if (seg.empty()) continue;
    if (seg.front() == '.') return std::nullopt;  // "..", ".", dotfiles (.git, .env)
    for (char c : seg)
      if (c == '\\' || c == '\0' || c == ':' || static_cast<unsigned char>(c) < 0x20) return std::nullopt;
    rel /= fs::path(std::string(seg));
  }
  if (rel.empty()) rel = "index.html";
  std::error_code ec;
  const fs::path canon_root = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  fs::path p = canon_root / rel;
  if (fs::is_directory(p, ec)) p /= "index.html";
  const fs::path canon = fs::canonical(p, ec);
  if (ec || !fs::is_regular_file(canon, ec)) return std::nullopt;
  const std::string r = canon_root.string() + "/";
  if (canon.string().rfind(r, 0) != 0) return std::nullopt;  // a symlink pointing out of the root
  return canon;
}

const char* mime_type(std::string_view filename) {
  const std::size_t dot = filename.rfind('.');
  if (dot == std::string_view::npos) return "application/octet-stream";
  std::string ext(filename.substr(dot + 1));
  for (char& c : ext) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  struct Entry {
    const char* ext;
    const char* type;
  };
  static constexpr Entry kTypes[] = {
      {"html", "text/html; charset=utf-8"},  {"htm", "text/html; charset=utf-8"},
      {"js", "text/javascript; charset=utf-8"}, {"mjs", "text/javascript; charset=utf-8"},
      {"css", "text/css; charset=utf-8"},    {"json", "application/json"},
      {"map", "application/json"},           {"svg", "image/svg+xml"},
      {"png", "image/png"},                  {"jpg", "image/jpeg"},
      {"jpeg", "image/jpeg"},                {"gif", "image/gif"},
      {"ico", "image/x-icon"},               {"webp", "image/webp"},
      {"wasm", "application/wasm"},          {"txt", "text/plain; charset=utf-8"},
      {"csv", "text/csv; charset=utf-8"},    {"ply", "application/octet-stream"},
      {"glb", "model/gltf-binary"},          {"gltf", "model/gltf+json"},
      {"bin", "application/octet-stream"},   {"woff", "font/woff"},
      {"woff2", "font/woff2"},               {"ttf", "font/ttf"},
      {"xml", "application/xml"},            {"pdf", "application/pdf"},
  };
  for (const auto& e : kTypes)
    if (ext == e.ext) return e.type;
  return "application/octet-stream";
}

fs::path default_static_dir(const fs::path& web_root) {
  std::error_code ec;
  if (fs::is_directory(web_root / "dist", ec)) return web_root / "dist";
  if (fs::is_regular_file(web_root / "index.html", ec)) return web_root;
  return {};
}

namespace {

// Text compresses 3-5x (the bundled three.js most of all); images and fonts are packed already.
bool compressible(std::string_view type) {
  return type.rfind("text/", 0) == 0 || type == "application/json" || type == "image/svg+xml" ||
         type == "application/xml" || type == "application/wasm";
}

}  // namespace

void add_static_routes(App& app, Router& r) {
  auto gz = std::make_shared<LruCache<std::string>>(16);  // by path + ETag: a rebuilt file is a new key
  r.set_fallback([&app, gz](Request& req) -> Response {
    if (req.path.rfind("/api/", 0) == 0 || req.path == "/api")
      throw ApiError(404, "not_found", "no route for " + req.path);
    const fs::path& root = app.config().static_dir;
    if (root.empty()) throw ApiError(404, "not_found", "this server has no front end configured (--static-dir)");
    const auto file = resolve_static_path(root, req.path);
    if (!file) throw ApiError(404, "not_found", "no file " + req.path);
    struct stat st {};
    if (::stat(file->c_str(), &st) != 0) throw ApiError(404, "not_found", "no file " + req.path);
    if (st.st_size > (256 << 20)) throw ApiError(500, "internal_error", "static file too large to serve");
    std::string etag = "\"";  // appends: see the -Wrestrict note in app.cpp
    etag += std::to_string(st.st_size);
    etag += '-';
    etag += std::to_string(st.st_mtim.tv_sec);
    etag += '.';
    etag += std::to_string(st.st_mtim.tv_nsec);
    etag += '"';
    Response res;
    if (!req.if_none_match.empty() && req.if_none_match == etag) {
      res = Response::bytes({}, mime_type(file->filename().string()), 304);
    } else {
      res = Response::bytes(read_file_bytes(*file), mime_type(file->filename().string()));
      if (compressible(res.content_type) && res.body.size() > 1024 && accepts_gzip(req.accept_encoding))
        use_gzip(res, gz->get(file->string() + etag, [&] { return std::make_shared<const std::string>(gzip_compress(res.body, 6)); }));
    }
    add_vary_accept_encoding(res);
    res.headers.emplace_back("ETag", etag);
    res.headers.emplace_back("Cache-Control", "no-cache");
    res.headers.emplace_back("X-Content-Type-Options", "nosniff");
    // The page is never framed by another site (clickjacking).
    res.headers.emplace_back("X-Frame-Options", "DENY");
    res.headers.emplace_back("Content-Security-Policy", "frame-ancestors 'none'");
    return res;
  });
}

}  // namespace throwmap::server
