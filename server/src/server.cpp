#include "throwmap/server/server.hpp"

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/version.hpp>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <latch>
#include <list>
#include <map>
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

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return out;
}

// "name:port" -> ("name", "port"); "[::1]:8080" -> ("[::1]", "8080"); no port -> "".
std::pair<std::string, std::string> split_host_port(const std::string& h) {
  const std::size_t colon = h.rfind(':');
  if (colon == std::string::npos) return {h, {}};
  if (h.front() == '[' && h.find(']') > colon) return {h, {}};  // "[::1]" alone
  if (h.front() != '[' && h.find(':') != colon) return {h, {}};  // a bare IPv6 address
  return {h.substr(0, colon), h.substr(colon + 1)};
}

// The Host form of a bind address: IPv6 in brackets.
std::string host_form(const std::string& bind) {
  boost::system::error_code ec;
  const auto addr = net::ip::make_address(bind, ec);
  if (!ec && addr.is_v6()) return "[" + lower(bind) + "]";
  return lower(bind);
}

bool host_allowed(const std::string& host_header, const HostPolicy& p) {
  if (host_header.empty()) return false;
  const std::string host = lower(host_header);
  const auto [name, port] = split_host_port(host);
  const std::string bound = std::to_string(p.port);
  const bool port_ok = port == bound || (port.empty() && p.port == 80);
  for (const char* n : {"127.0.0.1", "localhost", "[::1]"})
    if (name == n && port_ok) return true;
  // The bound address itself (192.168.1.4, 127.1.2.3), never 0.0.0.0 / ::, which some
  // browsers send to the local machine.
  boost::system::error_code ec;
  const auto bound_addr = net::ip::make_address(p.bind_host, ec);
  if (!ec && !bound_addr.is_unspecified() && name == host_form(p.bind_host) && port_ok) return true;
  for (const auto& a : p.allowed_hosts) {
    const std::string want = lower(a);
    const auto [wname, wport] = split_host_port(want);
    if (name == wname && (wport.empty() || wport == port)) return true;
  }
  return false;
}

// The fixed answer when every connection is busy.
const std::string& overloaded_reply() {
  static const std::string reply = [] {
    const std::string body = R"({"error":"overloaded","detail":"too many open connections; retry","field":null})";
    return "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nConnection: close\r\nRetry-After: 1\r\n"
           "Content-Length: " +
           std::to_string(body.size()) + "\r\n\r\n" + body;
  }();
  return reply;
}

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

bool is_loopback_host(const std::string& host) {
  if (host == "localhost") return true;
  boost::system::error_code ec;
  const auto addr = net::ip::make_address(host, ec);
  return !ec && addr.is_loopback();
}

std::optional<ApiError> check_request_source(const Request& req, const HostPolicy& policy) {
  if (!host_allowed(req.host, policy)) {
    if (req.host.empty()) return ApiError(400, "bad_request", "the request has no Host header", "Host");
    return ApiError(403, "host_not_allowed",
                    "this server does not answer to the host '" + req.host +
                        "' (a DNS-rebinding guard); use 127.0.0.1, localhost or [::1] with its port" +
                        (is_loopback_host(policy.bind_host) ? std::string()
                                                             : std::string(", or start it with --allowed-host NAME")),
                    "Host");
  }
  if (!req.origin.empty()) {
    const std::string o = lower(req.origin);
    const std::string h = lower(req.host);
    if (o != "http://" + h && o != "https://" + h)
      return ApiError(403, "cross_origin", "requests from the origin '" + req.origin + "' are refused; only the page this server serves may call it",
                      "Origin");
  }
  if (lower(req.sec_fetch_site) == "cross-site") {
    std::string path = req.target.substr(0, req.target.find('?'));
    const bool navigation = (req.method == Method::kGet || req.method == Method::kHead) &&
                            lower(req.sec_fetch_mode) == "navigate" && path.rfind("/api", 0) != 0;
    if (!navigation)
      return ApiError(403, "cross_origin", "cross-site requests are refused (Sec-Fetch-Site: cross-site)",
                      "Sec-Fetch-Site");
  }
  return std::nullopt;
}

class Session;

struct Server::Impl {
  App& app;
  ServerConfig config;
  HostPolicy policy;
  // Declared before ioc: sessions still queued in ioc decrement it while ioc is destroyed.
  std::atomic<std::size_t> connections{0};
  std::atomic<bool> stopping{false};
  std::atomic<std::size_t> queued_work{0};
  std::mutex sessions_mutex;
  std::list<std::weak_ptr<Session>> sessions;
  std::mutex clients_mutex;
  std::map<net::ip::address, std::size_t> per_client;  // open connections by remote address
  net::io_context ioc;
  tcp::acceptor acceptor;
  net::signal_set signals;
  std::optional<net::steady_timer> drain_timer;
  // After ioc: destroyed (joined) first, so no worker posts into a dead io_context.
  net::thread_pool workers;

  static int worker_count(int n) {
    if (n > 0) return n;
    const unsigned hw = std::thread::hardware_concurrency();
    return hw == 0 ? 2 : static_cast<int>(hw);
  }

  Impl(App& a, ServerConfig c)
      : app(a), config(std::move(c)), ioc(config.threads < 1 ? 1 : config.threads), acceptor(net::make_strand(ioc)),
        signals(ioc), workers(static_cast<std::size_t>(worker_count(config.worker_threads))) {
    if (config.worker_nice > 0) {
      // One task per pool thread: each waits at the latch until all have arrived, so every
      // thread runs exactly one and sets its own priority (the pool makes its threads itself).
      const auto n = static_cast<std::ptrdiff_t>(worker_count(config.worker_threads));
      auto all = std::make_shared<std::latch>(n);  // shared: a task may still be leaving wait()
      for (std::ptrdiff_t i = 0; i < n; ++i)
        net::post(workers, [all, nice = config.worker_nice] {
          (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), nice);
          all->arrive_and_wait();
        });
      all->wait();
    }
  }

  void do_accept();
  void on_accept(beast::error_code ec, tcp::socket socket);
  void begin_stop();
  void drain(std::chrono::steady_clock::time_point deadline);
  void release_client(const net::ip::address& addr) {
    std::lock_guard lock(clients_mutex);
    const auto it = per_client.find(addr);
    if (it != per_client.end() && --it->second == 0) per_client.erase(it);
  }
};

// One connection: read a request, dispatch, write the response, repeat while keep-alive.
class Session : public std::enable_shared_from_this<Session> {
 public:
  enum Phase { kIdle = 0, kHeader = 1, kBusy = 2 };

  Session(tcp::socket&& socket, Server::Impl& server, net::ip::address remote)
      : stream_(std::move(socket)), server_(server), remote_(std::move(remote)), read_timer_(stream_.get_executor()) {
    phase_since_ = steady_seconds();
  }
  ~Session() {
    server_.release_client(remote_);
    server_.connections.fetch_sub(1);
  }

  void start() {
    net::dispatch(stream_.get_executor(), beast::bind_front_handler(&Session::do_read, shared_from_this()));
  }

  // Called on shutdown: an idle connection closes now, a busy one after its response.
  void stop() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
      if (self->phase_ != kBusy) self->close();
    });
  }
  // Called when a new connection needs this one's slot: closes unless it got busy meanwhile.
  void evict() {
    evicted_ = true;  // not picked twice
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
      if (self->phase_ != kBusy) self->close();
    });
  }

  Phase phase() const { return static_cast<Phase>(phase_.load()); }
  bool evicted() const { return evicted_.load(); }
  double phase_since() const { return phase_since_.load(); }
  const net::ip::address& remote() const { return remote_; }

 private:
  void set_phase(Phase p) {
    phase_ = p;
    phase_since_ = steady_seconds();
  }

  // Own timer for reads (the tcp_stream's deadline would close the socket before a 408
  // could be sent): on expiry it cancels the read, which then answers or closes.
  void arm_read_timer(std::chrono::seconds after) {
    timed_out_ = false;
    const std::uint64_t gen = ++timer_gen_;  // a wait that already fired for an earlier read is ignored
    read_timer_.expires_after(after);
    read_timer_.async_wait([self = shared_from_this(), gen](beast::error_code ec) {
      if (ec || gen != self->timer_gen_) return;  // cancelled: the read finished first
      self->timed_out_ = true;
      beast::error_code cec;
      self->stream_.socket().cancel(cec);
    });
  }

  void do_read() {
    if (server_.stopping) return close();
    set_phase(kIdle);
    parser_.emplace();
    parser_->body_limit(server_.config.max_body_bytes);
    parser_->header_limit(static_cast<std::uint32_t>(server_.config.max_header_bytes));
    stream_.expires_never();
    if (buffer_.size() > 0) return read_header();  // a pipelined request is already here
    // Wait for the first byte of the next request with the idle timeout.
    arm_read_timer(server_.config.idle_timeout);
    stream_.socket().async_read_some(buffer_.prepare(4096), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->read_timer_.cancel();
      ++self->timer_gen_;
      if (ec || n == 0) return self->close();  // idle past the timeout, or the client left
      self->buffer_.commit(n);
      self->read_header();
    });
  }

  void read_header() {
    set_phase(kHeader);
    arm_read_timer(server_.config.header_timeout);
    http::async_read_header(stream_, buffer_, *parser_,
                            beast::bind_front_handler(&Session::on_header, shared_from_this()));
  }

  void on_header(beast::error_code ec, std::size_t) {
    read_timer_.cancel();
    if (!timed_out_) ++timer_gen_;
    if (ec) return on_read_error(ec);
    set_phase(kBusy);
    const auto& req = parser_->get();
    if (beast::iequals(req[http::field::expect], "100-continue")) {
      // curl waits a second for this before sending a body over 1 KiB.
      auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_, req.version());
      stream_.expires_after(server_.config.request_timeout);
      http::async_write(stream_, *cont, [self = shared_from_this(), cont](beast::error_code wec, std::size_t) {
        if (wec) return self->close();
        self->stream_.expires_never();
        self->read_body();
      });
      return;
    }
    read_body();
  }

  void read_body() {
    if (parser_->is_done()) return on_read({}, 0);
    arm_read_timer(server_.config.request_timeout);
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&Session::on_read, shared_from_this()));
  }

  void on_read_error(beast::error_code ec) {
    if (timed_out_ && ec == net::error::operation_aborted) {
      // Part of a request arrived and the rest did not in time.
      set_phase(kBusy);
      return send(error_response(408, "timeout", "the request did not arrive in time"), false, false, 11);
    }
    if (ec == http::error::end_of_stream || ec == net::error::operation_aborted || ec == beast::error::timeout ||
        ec == net::error::connection_reset || ec == net::error::eof)
      return close();
    // A malformed or oversized request: answer once, then close (the stream is out of sync).
    set_phase(kBusy);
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
    read_timer_.cancel();
    if (!timed_out_) ++timer_gen_;
    if (ec) return on_read_error(ec);
    auto& breq = parser_->get();
    Request req;
    req.method = method_from_string(std::string_view(breq.method_string().data(), breq.method_string().size()));
    req.target.assign(breq.target().data(), breq.target().size());
    req.body = std::move(breq.body());
    auto copy_field = [&](auto f, std::string& out) {
      const auto it = breq.find(f);
      if (it != breq.end()) out.assign(it->value().data(), it->value().size());
    };
    copy_field(http::field::authorization, req.authorization);
    copy_field(http::field::content_type, req.content_type);
    copy_field(http::field::if_none_match, req.if_none_match);
    copy_field(http::field::host, req.host);
    copy_field(http::field::origin, req.origin);
    copy_field("Sec-Fetch-Site", req.sec_fetch_site);
    copy_field("Sec-Fetch-Mode", req.sec_fetch_mode);
    copy_field(http::field::accept_encoding, req.accept_encoding);
    const bool keep_alive = breq.keep_alive();
    const unsigned version = breq.version();
    const bool head = req.method == Method::kHead;
    if (auto refused = check_request_source(req, server_.policy)) return send(error_response(*refused), false, head, version);
    if (server_.app.router().runs_on_worker(req)) {
      auto shared_req = std::make_shared<Request>(std::move(req));
      Response work;
      work.on_worker = [this, shared_req] { return server_.app.router().dispatch(*shared_req, server_.app.config().token); };
      return deliver(std::move(work), keep_alive, head, version);
    }
    deliver(server_.app.router().dispatch(req, server_.app.config().token), keep_alive, head, version);
  }

  // Runs `fn` on the worker pool and delivers what it returns on this session's strand.
  void run_on_worker(std::function<Response()> fn, bool keep_alive, bool head, unsigned version) {
    if (server_.queued_work.fetch_add(1) >= server_.config.max_queued_work) {
      server_.queued_work.fetch_sub(1);
      Response busy = error_response(503, "busy", "the server's workers are all busy; retry shortly");
      busy.headers.emplace_back("Retry-After", "1");
      return send(std::move(busy), keep_alive, head, version);
    }
    net::post(server_.workers, [self = shared_from_this(), fn = std::move(fn), keep_alive, version, head]() mutable {
      Response res;
      try {
        res = fn();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "throwmap-server: worker task failed: %s\n", e.what());
        res = error_response(500, "internal_error", "the server hit a bug; the request was not completed");
      }
      self->server_.queued_work.fetch_sub(1);
      net::post(self->stream_.get_executor(), [self, res = std::move(res), keep_alive, version, head]() mutable {
        self->deliver(std::move(res), keep_alive, head, version);
      });
    });
  }

  void deliver(Response res, bool keep_alive, bool head, unsigned version) {
    if (res.on_worker) return run_on_worker(std::move(res.on_worker), keep_alive, head, version);
    if (res.deferred) {
      deferred_ = std::move(res.deferred);
      deferred_started_ = std::chrono::steady_clock::now();
      return poll_deferred(keep_alive, head, version);
    }
    if (res.stream) return start_stream(std::move(res), keep_alive, head, version);
    if (res.events) {
      if (head) {  // the header of the stream, no body
        res.events.reset();
        res.body.clear();
        return send(std::move(res), false, true, version);
      }
      return start_events(std::move(res), version);
    }
    send(std::move(res), keep_alive, head, version);
  }

  // A response waiting for a job: polled on a timer, the I/O thread stays free.
  void poll_deferred(bool keep_alive, bool head, unsigned version) {
    std::optional<Response> ready;
    try {
      const bool final = std::chrono::steady_clock::now() - deferred_started_ > std::chrono::minutes(5);
      ready = deferred_->poll(final);
      if (!ready && final) ready = error_response(500, "internal_error", "the response never became ready");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "throwmap-server: deferred response failed: %s\n", e.what());
      ready = error_response(500, "internal_error", "the server hit a bug; the request was not completed");
    }
    if (ready) {
      deferred_.reset();
      return deliver(std::move(*ready), keep_alive, head, version);
    }
    if (!timer_) timer_.emplace(stream_.get_executor());
    timer_->expires_after(std::chrono::milliseconds(5));
    timer_->async_wait([self = shared_from_this(), keep_alive, head, version](beast::error_code ec) {
      if (ec) return self->close();
      self->poll_deferred(keep_alive, head, version);
    });
  }

  // A streamed body: header, then each piece as one chunk, made on the worker pool while
  // the previous one is written (one piece in memory per connection).
  void start_stream(Response res, bool keep_alive, bool head, unsigned version) {
    auto msg = std::make_shared<http::response<http::empty_body>>();
    msg->version(version);
    msg->result(static_cast<unsigned>(res.status));
    msg->set(http::field::server, kServerName);
    msg->set(http::field::content_type, res.content_type);
    for (auto& [k, v] : res.headers) msg->set(k, v);
    msg->keep_alive(keep_alive && !server_.stopping);
    msg->chunked(true);
    auto sr = std::make_shared<http::response_serializer<http::empty_body>>(*msg);
    source_ = head ? nullptr : std::move(res.stream);
    stream_.expires_after(server_.config.request_timeout);
    http::async_write_header(stream_, *sr, [self = shared_from_this(), msg, sr](beast::error_code ec, std::size_t) {
      if (ec) return self->close();
      if (!self->source_) return self->after_write(msg->keep_alive());
      self->stream_keep_alive_ = msg->keep_alive();
      self->stream_next();
    });
  }

  void stream_next() {
    net::post(server_.workers, [self = shared_from_this()] {
      auto piece = std::make_shared<std::string>();
      bool more = false;
      bool failed = false;
      try {
        more = self->source_->next(*piece);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "throwmap-server: streamed body failed: %s\n", e.what());
        failed = true;  // the client sees a truncated chunked body, never a silent short file
      }
      net::post(self->stream_.get_executor(), [self, piece, more, failed] {
        if (failed) return self->close();
        std::string framed;
        if (!piece->empty()) {
          char size[32];
          std::snprintf(size, sizeof size, "%zx\r\n", piece->size());
          framed = size;
          framed += *piece;
          framed += "\r\n";
        }
        if (!more) framed += "0\r\n\r\n";
        self->chunk_ = std::move(framed);
        self->stream_.expires_after(self->server_.config.request_timeout);
        net::async_write(self->stream_, net::buffer(self->chunk_), [self, more](beast::error_code ec, std::size_t) {
          if (ec) return self->close();
          if (more) return self->stream_next();
          self->source_.reset();
          self->after_write(self->stream_keep_alive_);
        });
      });
    });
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
      if (!no_body) msg->content_length(res.body.size());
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
      if (!self->timer_) self->timer_.emplace(self->stream_.get_executor());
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
    read_timer_.cancel();
  }

  beast::tcp_stream stream_;
  Server::Impl& server_;
  net::ip::address remote_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<EventSource> events_;
  std::shared_ptr<Deferred> deferred_;
  std::chrono::steady_clock::time_point deferred_started_;
  std::shared_ptr<BodySource> source_;
  std::string chunk_;
  bool stream_keep_alive_ = false;
  std::optional<net::steady_timer> timer_;
  net::steady_timer read_timer_;
  std::uint64_t timer_gen_ = 0;
  bool timed_out_ = false;
  std::string event_text_;
  std::atomic<int> phase_{kIdle};
  std::atomic<bool> evicted_{false};
  std::atomic<double> phase_since_{0.0};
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
  beast::error_code rec;
  const net::ip::address remote = socket.remote_endpoint(rec).address();
  // Copies taken under the lock and released after it: a Session may die with the last
  // copy, and its destructor takes clients_mutex.
  std::vector<std::shared_ptr<Session>> live;
  {
    std::lock_guard lock(sessions_mutex);
    sessions.remove_if([](const std::weak_ptr<Session>& w) { return w.expired(); });
    live.reserve(sessions.size());
    for (const auto& w : sessions)
      if (auto s = w.lock()) live.push_back(std::move(s));
  }
  std::shared_ptr<Session> victim;
  bool refuse = false;
  {
    std::lock_guard lock(clients_mutex);
    const auto count_of = [&](const net::ip::address& a) {
      const auto it = per_client.find(a);
      return it == per_client.end() ? std::size_t{0} : it->second;
    };
    const bool client_full = count_of(remote) >= config.max_connections_per_client;
    const bool server_full = connections.load() >= config.max_connections;
    if (client_full || server_full) {
      // The oldest idle (or header-reading) connection, of this client when it is the one
      // over its share, else of the client holding the most connections.
      std::size_t best_count = 0;
      double best_since = 0.0;
      for (const auto& s : live) {
        if (s->phase() == Session::kBusy || s->evicted()) continue;
        if (client_full && s->remote() != remote) continue;
        const std::size_t n = count_of(s->remote());
        const double since = s->phase_since();
        if (!victim || n > best_count || (n == best_count && since < best_since)) {
          victim = s;
          best_count = n;
          best_since = since;
        }
      }
      refuse = !victim;
    }
    if (!refuse) ++per_client[remote];
  }
  if (refuse) {
    beast::error_code wec;
    socket.non_blocking(true, wec);
    socket.write_some(net::buffer(overloaded_reply()), wec);
    socket.close(wec);
    return do_accept();
  }
  if (victim) victim->evict();
  connections.fetch_add(1);
  auto session = std::make_shared<Session>(std::move(socket), *this, remote);
  {
    std::lock_guard lock(sessions_mutex);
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
  std::vector<std::shared_ptr<Session>> live;  // released after the lock (see on_accept)
  {
    std::lock_guard lock(sessions_mutex);
    for (auto& w : sessions)
      if (auto s = w.lock()) live.push_back(std::move(s));
  }
  for (auto& s : live) s->stop();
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
  impl_->policy.bind_host = impl_->config.host;
  impl_->policy.allowed_hosts = impl_->config.allowed_hosts;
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
  impl_->policy.port = acc.local_endpoint().port();
}

Server::~Server() = default;

std::uint16_t Server::port() const { return impl_->acceptor.local_endpoint().port(); }

namespace {
// I/O threads ask for a short time slice: under EEVDF (Linux 6.12 and later) a waking task
// with a shorter slice gets the earlier deadline and preempts a running one with a longer
// slice, so a request that arrives while jobs and plans fill the cores waits about 0.1 ms
// for its thread instead of a default 3 ms slice of theirs. Older kernels ignore the field;
// no privilege is needed, and a failure leaves the default.
struct SchedAttr {  // the kernel's struct sched_attr (its header clashes with glibc's sched.h)
  std::uint32_t size;
  std::uint32_t sched_policy;
  std::uint64_t sched_flags;
  std::int32_t sched_nice;
  std::uint32_t sched_priority;
  std::uint64_t sched_runtime;
  std::uint64_t sched_deadline;
  std::uint64_t sched_period;
};

void ask_short_slice() {
  SchedAttr a{};
  a.size = sizeof a;
  a.sched_policy = SCHED_OTHER;
  a.sched_runtime = 100'000;  // [ns], the kernel's minimum custom slice
  (void)::syscall(SYS_sched_setattr, 0, &a, 0);
}
}  // namespace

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
  for (int i = 1; i < im.config.threads; ++i)
    threads.emplace_back([&im] {
      ask_short_slice();
      im.ioc.run();
    });
  ask_short_slice();
  im.ioc.run();
  for (auto& t : threads) t.join();
  im.workers.join();  // handlers in flight finish (their responses go nowhere now)
  // Cancels running jobs at their next check and persists how each one ended.
  im.app.jobs().shutdown();
}

void Server::stop() {
  net::post(impl_->ioc, [im = impl_.get()] { im->begin_stop(); });
}

}  // namespace throwmap::server
