// gzip Content-Encoding of the mesh buffer, the SRM points and the front end's text files:
// only when Accept-Encoding allows it, always with Vary, and the bytes inflate to the
// plain answer exactly.
#include <gtest/gtest.h>
#include <zlib.h>

#include <string>

#include "../../server/src/compress.hpp"
#include "server_test_support.hpp"

namespace throwmap::server {
namespace {

using test::body_json;
using test::make_request;

std::string gunzip(const std::string& gz) {
  z_stream zs{};
  EXPECT_EQ(inflateInit2(&zs, 15 + 16), Z_OK);
  std::string out;
  char buf[1 << 15];
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(gz.data()));
  zs.avail_in = static_cast<uInt>(gz.size());
  int rc = Z_OK;
  while (rc == Z_OK) {
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof buf;
    rc = inflate(&zs, Z_NO_FLUSH);
    out.append(buf, sizeof buf - zs.avail_out);
  }
  inflateEnd(&zs);
  EXPECT_EQ(rc, Z_STREAM_END);
  return out;
}

std::string header(const Response& r, const std::string& name) {
  for (const auto& [k, v] : r.headers)
    if (k == name) return v;
  return {};
}

class Compression : public ::testing::Test {
 protected:
  Compression() : app_(config()) {}
  AppConfig config() {
    AppConfig c = test::arm_config(dir_.path() / "data");
    test::write_text(dir_.path() / "static" / "index.html", "<!doctype html>" + std::string(4000, 'x'));
    test::write_text(dir_.path() / "static" / "small.js", "let a = 1;");
    c.static_dir = dir_.path() / "static";
    return c;
  }
  Response call(const std::string& target, const std::string& accept = {}) {
    Request r = make_request(Method::kGet, target);
    r.accept_encoding = accept;
    return app_.router().dispatch(r);
  }
  test::TempDir dir_;
  App app_;
};

TEST(AcceptEncoding, ParsesCodingsAndWeights) {
  EXPECT_TRUE(accepts_gzip("gzip"));
  EXPECT_TRUE(accepts_gzip("gzip, deflate, br, zstd"));
  EXPECT_TRUE(accepts_gzip("br;q=1.0, GZIP;q=0.5"));
  EXPECT_TRUE(accepts_gzip("*"));
  EXPECT_FALSE(accepts_gzip(""));
  EXPECT_FALSE(accepts_gzip("identity"));
  EXPECT_FALSE(accepts_gzip("br, deflate"));
  EXPECT_FALSE(accepts_gzip("gzip;q=0"));
  EXPECT_FALSE(accepts_gzip("gzip; q=0.000"));
  EXPECT_FALSE(accepts_gzip("gzipx"));
}

TEST(Gzip, RoundTrips) {
  std::string data;
  for (int i = 0; i < 100000; ++i) data += static_cast<char>(i % 7);
  const std::string gz = gzip_compress(data);
  EXPECT_LT(gz.size(), data.size() / 10);
  EXPECT_EQ(gunzip(gz), data);
  EXPECT_EQ(gunzip(gzip_compress("")), "");
}

TEST_F(Compression, MeshBufferIsGzippedOnlyWhenAccepted) {
  for (const char* set : {"visual", "collision"}) {
    const std::string url = std::string("/api/robot/meshes.bin?set=") + set;
    const Response plain = call(url);
    ASSERT_EQ(plain.status, 200);
    EXPECT_EQ(header(plain, "Content-Encoding"), "");
    EXPECT_EQ(header(plain, "Vary"), "Accept-Encoding");
    const Response gz = call(url, "gzip, deflate, br");
    ASSERT_EQ(gz.status, 200);
    EXPECT_EQ(header(gz, "Content-Encoding"), "gzip");
    EXPECT_EQ(header(gz, "Vary"), "Accept-Encoding");
    EXPECT_EQ(header(gz, "ETag"), header(plain, "ETag"));
    EXPECT_EQ(header(gz, "X-Uncompressed-Length"), std::to_string(plain.payload().size()));
    EXPECT_EQ(gunzip(gz.payload()), plain.payload());
    EXPECT_EQ(header(call(url, "gzip;q=0"), "Content-Encoding"), "");
  }
}

TEST_F(Compression, SrmPointsAreGzippedOnlyWhenAccepted) {
  Request post = make_request(Method::kPost, "/api/srm",
                              R"({"chain_base": "base", "chain_tip": "tool", "samples": 3000, "seed": 3})");
  post.content_type = "application/json";
  const Response r = app_.router().dispatch(post);
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string id = body_json(r)["id"];
  ASSERT_EQ(test::wait_job(app_.jobs(), id).state, JobState::kDone);
  const Response plain = call("/api/srm/" + id + "/points");
  ASSERT_EQ(plain.status, 200);
  EXPECT_EQ(header(plain, "Content-Encoding"), "");
  EXPECT_EQ(header(plain, "Vary"), "Accept-Encoding");
  const Response gz = call("/api/srm/" + id + "/points", "gzip");
  ASSERT_EQ(gz.status, 200);
  EXPECT_EQ(header(gz, "Content-Encoding"), "gzip");
  EXPECT_EQ(header(gz, "X-Point-Count"), header(plain, "X-Point-Count"));
  EXPECT_EQ(gunzip(gz.payload()), plain.payload());
}

TEST_F(Compression, StaticTextIsGzippedSmallFilesAreNot) {
  const Response plain = call("/index.html");
  ASSERT_EQ(plain.status, 200);
  EXPECT_EQ(header(plain, "Content-Encoding"), "");
  const Response gz = call("/index.html", "gzip");
  EXPECT_EQ(header(gz, "Content-Encoding"), "gzip");
  EXPECT_EQ(header(gz, "Vary"), "Accept-Encoding");
  EXPECT_LT(gz.payload().size(), plain.payload().size());
  EXPECT_EQ(gunzip(gz.payload()), plain.payload());
  EXPECT_EQ(header(call("/small.js", "gzip"), "Content-Encoding"), "");  // under 1 KiB: not worth it
}

}  // namespace
}  // namespace throwmap::server
