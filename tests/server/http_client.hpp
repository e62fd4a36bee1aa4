// A small synchronous Beast HTTP/1.1 client for the integration tests (keeps the
// connection open between requests, like a browser).
#pragma once

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <map>
#include <string>

namespace throwmap::server::test {

struct HttpResult {
  int status = 0;
  std::map<std::string, std::string> headers;
  std::string body;
  bool keep_alive = false;
};

class HttpClient {
 public:
  explicit HttpClient(std::uint16_t port) : stream_(ioc_) { connect(port); }

  void connect(std::uint16_t port) {
    port_ = port;
    boost::beast::error_code ec;
    stream_.socket().close(ec);
    stream_.connect(boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port));
  }

  HttpResult request(boost::beast::http::verb method, const std::string& target, const std::string& body = {},
                     const std::map<std::string, std::string>& headers = {}) {
    namespace http = boost::beast::http;
    http::request<http::string_body> req{method, target, 11};
    req.set(http::field::host, "127.0.0.1:" + std::to_string(port_));
    if (!body.empty()) req.set(http::field::content_type, "application/json");
    for (const auto& [k, v] : headers) req.set(k, v);
    req.body() = body;
    req.prepare_payload();
    http::write(stream_, req);
    return read(method == http::verb::head);
  }

  HttpResult read(bool head = false) {
    namespace http = boost::beast::http;
    http::response_parser<http::string_body> parser;
    parser.body_limit(1ull << 32);
    parser.skip(head);
    http::read(stream_, buffer_, parser);
    HttpResult r;
    auto& res = parser.get();
    r.status = static_cast<int>(res.result_int());
    for (const auto& f : res) r.headers[std::string(f.name_string())] = std::string(f.value());
    r.body = std::move(res.body());
    r.keep_alive = res.keep_alive();
    return r;
  }

  // Raw bytes in, everything until the server closes out.
  std::string raw(const std::string& bytes) {
    boost::asio::write(stream_.socket(), boost::asio::buffer(bytes));
    std::string out;
    boost::beast::error_code ec;
    char buf[4096];
    for (;;) {
      const std::size_t n = stream_.socket().read_some(boost::asio::buffer(buf), ec);
      if (ec) break;
      out.append(buf, n);
    }
    return out;
  }

  boost::beast::tcp_stream& stream() { return stream_; }
  // The Host header value the server answers to.
  std::string host() const { return "127.0.0.1:" + std::to_string(port_); }

 private:
  boost::asio::io_context ioc_;
  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  std::uint16_t port_ = 0;
};

}  // namespace throwmap::server::test
