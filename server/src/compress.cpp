#include "compress.hpp"

#include <zlib.h>

#include <cctype>
#include <stdexcept>

namespace throwmap::server {

namespace {

std::string lower_trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  std::string out(s.substr(a, b - a));
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

bool accepts_gzip(std::string_view header) {
  std::size_t i = 0;
  while (i <= header.size()) {
    std::size_t j = header.find(',', i);
    if (j == std::string_view::npos) j = header.size();
    const std::string_view item = header.substr(i, j - i);
    i = j + 1;
    const std::size_t semi = item.find(';');
    const std::string coding = lower_trim(item.substr(0, semi));
    if (coding != "gzip" && coding != "x-gzip" && coding != "*") continue;
    if (semi == std::string_view::npos) return true;
    const std::string param = lower_trim(item.substr(semi + 1));
    if (param.rfind("q=", 0) != 0) return true;
    // q=0, q=0.0, q=0.000 refuse; any other weight accepts.
    const std::string q = param.substr(2);
    return q.find_first_not_of("0.") != std::string::npos;
  }
  return false;
}

std::string gzip_compress(std::string_view data, int level) {
  if (data.size() > 0xffffffffu) throw std::length_error("gzip: a single buffer over 4 GiB");
  z_stream zs{};
  // windowBits 15 + 16: a gzip header and trailer instead of zlib's.
  if (deflateInit2(&zs, level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("zlib: deflateInit2 failed");
  std::string out;
  out.resize(deflateBound(&zs, static_cast<uLong>(data.size())));
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&zs, Z_FINISH);
  const std::size_t n = zs.total_out;
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw std::runtime_error("zlib: deflate did not finish");
  out.resize(n);
  return out;
}

void add_vary_accept_encoding(Response& res) { res.headers.emplace_back("Vary", "Accept-Encoding"); }

void use_gzip(Response& res, std::shared_ptr<const std::string> gz) {
  res.body.clear();
  res.shared_body = std::move(gz);
  res.headers.emplace_back("Content-Encoding", "gzip");
}

}  // namespace throwmap::server
