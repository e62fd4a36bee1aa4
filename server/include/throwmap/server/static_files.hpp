// Static front-end files: safe path resolution (no traversal, no symlink escape) and MIME types.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace throwmap::server {

// The file under `root` that a decoded URL path names ("/" -> index.html), or nullopt when
// the path is refused (".." or "." segments, backslashes, NUL, hidden files, a result
// outside root after resolving symlinks) or names no regular file.
std::optional<std::filesystem::path> resolve_static_path(const std::filesystem::path& root, std::string_view url_path);

// Content type for a file name by extension; application/octet-stream when unknown.
const char* mime_type(std::string_view filename);

// web/dist when it exists, else web/ under `web_root`, else empty.
std::filesystem::path default_static_dir(const std::filesystem::path& web_root);

}  // namespace throwmap::server
