// Private: gzip Content-Encoding for the large binary answers (mesh buffer, SRM points) and
// the front end's text files. Float buffers of meshes compress about 4x; over a tunnel the
// bytes, not the CPU, are what the viewer waits for. Compressed copies are cached by the
// callers next to the plain ones.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "throwmap/server/http_types.hpp"

namespace throwmap::server {

// True when an Accept-Encoding header value allows gzip (q=0 refuses it).
bool accepts_gzip(std::string_view accept_encoding);

// RFC 1952 gzip of `data`. Level 1 for the float buffers: on the 9.8 MB shell buffer it is
// 4x faster than level 6 (0.22 s vs 0.94 s) for 3 % more bytes (2.73 vs 2.65 MB), and a
// new map's points are compressed on their first request.
std::string gzip_compress(std::string_view data, int level = 1);

// The body of `res` replaced by `gz` (the gzip of the same bytes) with
// Content-Encoding: gzip; every variant says Vary: Accept-Encoding.
void use_gzip(Response& res, std::shared_ptr<const std::string> gz);
void add_vary_accept_encoding(Response& res);

}  // namespace throwmap::server
