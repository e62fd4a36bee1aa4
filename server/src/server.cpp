#include "throwmap/server/server.hpp"

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/version.hpp>
#include <atomic>
#include <cstdio>
#include <list>
#include <optional>
#include <thread>

#include "throwmap/error.hpp"

namespace throwmap::server {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

const std::string kServerName = std::string("throwmap/") + THROWMAP_VERSION;

}  // namespace

bool is_loopback_host(const std::string& host) {
  if (host == "localhost") return true;
  boost::system::error_code ec;
  const auto addr = net::ip::make_address(host, ec);
  return !ec && addr.is_loopback();
}

class Session;

struct Server::Impl {
  App& app;
  ServerConfig config;
  // Declared before ioc: sessions still queued in ioc decrement it while ioc is destroyed.
  std::atomic<std::size_t> connections{0};
  std::atomic<bool> stopping{false};
  std::mutex sessions_mutex;
  std::list<std::weak_ptr<Session>> sessions;
  net::io_context ioc;
  tcp::acceptor acceptor;
  net::signal_set signals;
  std::optional<net::steady_timer> drain_timer;

  Impl(App& a, ServerConfig c)
      : app(a), config(std::move(c)), ioc(config.threads < 1 ? 1 : config.threads), acceptor(net::make_strand(ioc)),
        signals(ioc) {}

  void do_accept();
  void on_accept(beast::error_code ec, tcp::socket socket);
  void begin_stop();
  void drain(std::chrono::steady_clock::time_point deadline);
};

// One connection: read a request, dispatch, write the response, repeat while keep-alive.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket&& socket, Server::Impl& server) : stream_(std::move(socket)), server_(server) {}
  ~Session() { server_.connections.fetch_sub(1); }

  void start() {
    net::dispatch(stream_.get_executor(), beast::bind_front_handler(&Session::do_read, shared_from_this()));
  }

  // Called on shutdown: an idle connection closes now, a busy one after its response.
  void stop() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
      if (!self->busy_) self->close();
    });
  }

 private:
  void do_read() {
    if (server_.stopping) return close();
    busy_ = false;
    parser_.emplace();
    parser_->body_limit(server_.config.max_body_bytes);
    parser_->header_limit(static_cast<std::uint32_t>(server_.config.max_header_bytes));
    stream_.expires_after(server_.config.request_timeout);
    http::async_read_header(stream_, buffer_, *parser_,
                            beast::bind_front_handler(&Session::on_header, shared_from_this()));
  }

  void on_header(beast::error_code ec, std::size_t) {
    if (ec) return on_read_error(ec);
    busy_ = true;
    const auto& req = parser_->get();
    if (beast::iequals(req[http::field::expect], "100-continue")) {
      // curl waits a second for this before sending a body over 1 KiB.
      auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_, req.version());
      http::async_write(stream_, *cont, [self = shared_from_this(), cont](beast::error_code wec, std::size_t) {
        if (wec) return self->close();
        self->read_body();
      });
      return;
    }
    read_body();
  }

  void read_body() {
    if (parser_->is_done()) return on_read({}, 0);
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&Session::on_read, shared_from_this()));
  }

  void on_read_error(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == net::error::operation_aborted || ec == beast::error::timeout ||
        ec == net::error::connection_reset || ec == net::error::eof)
      return close();
    // A malformed or oversized request: answer once, then close (the stream is out of sync).
    busy_ = true;
    Response res;
    if (ec == http::error::body_limit)
      res = error_response(413, "too_large",
                           "request body over " + std::to_string(server_.config.max_body_bytes) + " bytes");
    else if (ec == http::error::header_limit)
      res = error_response(431, "too_large", "request headers too large");
    else
      res = error_response(400, "bad_request", "malformed HTTP request: " + ec.message());
    send(std::move(res), false, false, 11);
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec) return on_read_error(ec);
    auto& breq = parser_->get();
    Request req;
    req.method = method_from_string(std::string_view(breq.method_string().data(), breq.method_string().size()));
    req.target.assign(breq.target().data(), breq.target().size());
    req.body = std::move(breq.body());
    auto copy_field = [&](http::field f, std::string& out) {
      const auto it = breq.find(f);
      if (it != breq.end()) out.assign(it->value().data(), it->value().size());
    };
    copy_field(http::field::authorization, req.authorization);
    copy_field(http::field::content_type, req.content_type);
    copy_field(http::field::if_none_match, req.if_none_match);
    copy_field(http::field::accept_encoding, req.accept_encoding);
    const bool keep_alive = breq.keep_alive();
    const unsigned version = breq.version();
    Response res = server_.app.router().dispatch(req, server_.app.config().token);
    if (res.events) return start_events(std::move(res), version);
    send(std::move(res), keep_alive, req.method == Method::kHead, version);
  }

  // A shared buffer: header first, then the caller's bytes as they are (no copy).
  void send_shared(Response res, bool keep_alive, bool head, unsigned version) {
    auto msg = std::make_shared<http::response<http::empty_body>>();
    msg->version(version);
    msg->result(static_cast<unsigned>(res.status));
    msg->set(http::field::server, kServerName);
    msg->set(http::field::content_type, res.content_type);
    for (auto& [k, v] : res.headers) msg->set(k, v);
    msg->keep_alive(keep_alive && !server_.stopping);
    msg->content_length(res.shared_body->size());
    auto sr = std::make_shared<http::response_serializer<http::empty_body>>(*msg);
    auto body = head ? nullptr : res.shared_body;
    stream_.expires_after(server_.config.request_timeout);
    http::async_write_header(stream_, *sr, [self = shared_from_this(), msg, sr, body](beast::error_code ec, std::size_t) {
      if (ec) return self->close();
      if (!body) return self->after_write(msg->keep_alive());
      self->stream_.expires_after(self->server_.config.request_timeout);
      net::async_write(self->stream_, net::buffer(*body), [self, msg, body](beast::error_code wec, std::size_t) {
        if (wec) return self->close();
        self->after_write(msg->keep_alive());
      });
    });
  }

  void after_write(bool keep_alive) {
    if (!keep_alive) return close();
    do_read();
  }

  void send(Response res, bool keep_alive, bool head, unsigned version) {
    if (res.shared_body && res.status != 304 && res.status != 204) return send_shared(std::move(res), keep_alive, head, version);
    auto msg = std::make_shared<http::response<http::string_body>>();
    msg->version(version);
    msg->result(static_cast<unsigned>(res.status));
    msg->set(http::field::server, kServerName);
    const bool no_body = res.status == 204 || res.status == 304;
    if (!no_body) msg->set(http::field::content_type, res.content_type);
    for (auto& [k, v] : res.headers) msg->set(k, v);
    msg->keep_alive(keep_alive && !server_.stopping);
    if (head) {
      msg->content_length(res.body.size());
    } else if (!no_body) {
      msg->body() = std::move(res.body);
      msg->prepare_payload();
    }
    stream_.expires_after(server_.config.request_timeout);
    http::async_write(stream_, *msg, [self = shared_from_this(), msg](beast::error_code ec, std::size_t) {
      if (ec || !msg->keep_alive()) return self->close();
      self->do_read();
    });
  }

  // text/event-stream: header now, then whatever the source yields every poll interval.
  void start_events(Response res, unsigned version) {
    events_ = std::move(res.events);
    auto head = std::make_shared<http::response<http::empty_body>>(http::status::ok, version);
    head->set(http::field::server, kServerName);
    head->set(http::field::content_type, "text/event-stream");
    for (auto& [k, v] : res.headers) head->set(k, v);
    head->keep_alive(false);  // the body ends when the connection does
    auto sr = std::make_shared<http::response_serializer<http::empty_body>>(*head);
    stream_.expires_after(server_.config.request_timeout);
    http::async_write_header(stream_, *sr, [self = shared_from_this(), head, sr](beast::error_code ec, std::size_t) {
      if (ec) return self->close();
      self->timer_.emplace(self->stream_.get_executor());
      self->poll_events();
    });
  }

  void poll_events() {
    EventSource::Chunk chunk;
    try {
      chunk = events_->poll();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "throwmap-server: event stream failed: %s\n", e.what());
      return close();
    }
    if (server_.stopping) {
      chunk.text += "event: shutdown\ndata: {}\n\n";
      chunk.done = true;
    }
    if (chunk.text.empty()) return wait_events();
    event_text_ = std::move(chunk.text);
    const bool done = chunk.done;
    stream_.expires_after(server_.config.request_timeout);
    net::async_write(stream_, net::buffer(event_text_), [self = shared_from_this(), done](beast::error_code ec, std::size_t) {
      if (ec || done) return self->close();
      self->wait_events();
    });
  }

  void wait_events() {
    timer_->expires_after(server_.app.config().sse_poll_interval);
    timer_->async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->close();
      self->poll_events();
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.socket().close(ec);
    if (timer_) timer_->cancel();
  }

  beast::tcp_stream stream_;
  Server::Impl& server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<EventSource> events_;
  std::optional<net::steady_timer> timer_;
  std::string event_text_;
  bool busy_ = false;
};

void Server::Impl::do_accept() {
  acceptor.async_accept(net::make_strand(ioc), beast::bind_front_handler(&Server::Impl::on_accept, this));
}

void Server::Impl::on_accept(beast::error_code ec, tcp::socket socket) {
  if (stopping || !acceptor.is_open()) return;
  if (ec) {
    // EMFILE and friends: keep accepting; the listener must outlive a bad moment.
    if (ec != net::error::operation_aborted) std::fprintf(stderr, "throwmap-server: accept: %s\n", ec.message().c_str());
    return do_accept();
  }
  if (connections.load() >= config.max_connections) {
    static const std::string busy =
        "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nConnection: close\r\nRetry-After: 1\r\n"
        "Content-Length: 81\r\n\r\n{\"error\":\"overloaded\",\"detail\":\"too many open connections; retry\",\"field\":null}";
    beast::error_code wec;
    socket.non_blocking(true, wec);
    socket.write_some(net::buffer(busy), wec);
    socket.close(wec);
    return do_accept();
  }
  connections.fetch_add(1);
  auto session = std::make_shared<Session>(std::move(socket), *this);
  {
    std::lock_guard lock(sessions_mutex);
    sessions.remove_if([](const std::weak_ptr<Session>& w) { return w.expired(); });
    sessions.push_back(session);
  }
  session->start();
  do_accept();
}

void Server::Impl::begin_stop() {
  if (stopping.exchange(true)) return;
  net::post(acceptor.get_executor(), [this] {
    beast::error_code ec;
    acceptor.close(ec);
  });
  signals.cancel();
  {
    std::lock_guard lock(sessions_mutex);
    for (auto& w : sessions)
      if (auto s = w.lock()) s->stop();
  }
  drain_timer.emplace(ioc);
  drain(std::chrono::steady_clock::now() + config.shutdown_grace);
}

void Server::Impl::drain(std::chrono::steady_clock::time_point deadline) {
  if (connections.load() == 0 || std::chrono::steady_clock::now() >= deadline) {
    ioc.stop();
    return;
  }
  drain_timer->expires_after(std::chrono::milliseconds(20));
  drain_timer->async_wait([this, deadline](beast::error_code) { drain(deadline); });
}

Server::Server(App& app, ServerConfig config) : impl_(std::make_unique<Impl>(app, std::move(config))) {
  if (!is_loopback_host(impl_->config.host) && app.config().token.empty())
    throw InputError("--host", "binding the non-loopback address '" + impl_->config.host +
                                   "' needs a bearer token (--token or THROWMAP_TOKEN)");
  boost::system::error_code ec;
  net::ip::address addr = impl_->config.host == "localhost" ? net::ip::make_address("127.0.0.1")
                                                           : net::ip::make_address(impl_->config.host, ec);
  if (ec) throw InputError("--host", "'" + impl_->config.host + "' is not an IP address");
  const tcp::endpoint ep(addr, impl_->config.port);
  auto& acc = impl_->acceptor;
  acc.open(ep.protocol(), ec);
  if (!ec) acc.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acc.bind(ep, ec);
  if (!ec) acc.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + impl_->config.host + ":" + std::to_string(impl_->config.port) + ": " +
                             ec.message());
}

Server::~Server() = default;

std::uint16_t Server::port() const { return impl_->acceptor.local_endpoint().port(); }

void Server::run() {
  auto& im = *impl_;
  if (im.config.handle_signals) {
    im.signals.add(SIGINT);
    im.signals.add(SIGTERM);
    im.signals.async_wait([&im](beast::error_code ec, int) {
      if (!ec) im.begin_stop();
    });
  }
  net::post(im.acceptor.get_executor(), [&im] { im.do_accept(); });
  std::vector<std::thread> threads;
  for (int i = 1; i < im.config.threads; ++i) threads.emplace_back([&im] { im.ioc.run(); });
  im.ioc.run();
  for (auto& t : threads) t.join();
  // Cancels running jobs at their next check and persists how each one ended.
  im.app.jobs().shutdown();
}

void Server::stop() {
  net::post(impl_->ioc, [im = impl_.get()] { im->begin_stop(); });
}

}  // namespace throwmap::server
