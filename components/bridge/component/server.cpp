#include "server.hpp"

#include "sbnav/bridge/session.hpp"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <spdlog/spdlog.h>

#include <chrono>
#include <list>
#include <mutex>
#include <thread>

namespace sbnav::bridge {
namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

namespace {

/// Whether a Sec-WebSocket-Protocol header value ("a, b") lists the subprotocol.
bool offers(beast::string_view header, const std::string& proto) {
  std::string s(header);
  std::size_t at = 0;
  while (at <= s.size()) {
    std::size_t end = s.find(',', at);
    if (end == std::string::npos) end = s.size();
    std::string item = s.substr(at, end - at);
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    if (b != std::string::npos && item.substr(b, e - b + 1) == proto) return true;
    at = end + 1;
  }
  return false;
}

}  // namespace

struct Server::Impl : std::enable_shared_from_this<Server::Impl> {
  struct Client {
    explicit Client(tcp::socket s) : ws(std::move(s)) {}
    websocket::stream<beast::tcp_stream> ws;
    beast::flat_buffer read_buffer;
    std::string peer;
    // Guarded by Impl::mutex:
    Session session;
    std::unique_ptr<ClientQueue> queue;
    bool open = false, writing = false, wake_posted = false, closing = false, gone = false;
    Outgoing current;
    std::array<std::uint8_t, 13> header{};
    ClientStats stats;
  };
  using ClientPtr = std::shared_ptr<Client>;

  explicit Impl(ServerOptions o) : opts(std::move(o)), acceptor(io) {}

  void listen() {
    boost::system::error_code ec;
    const auto address = net::ip::make_address(opts.bind, ec);
    const std::string where = opts.bind + ":" + std::to_string(opts.port);
    if (ec) throw ListenError("bind address '" + opts.bind + "' is not an IP address");
    const tcp::endpoint ep(address, opts.port);
    acceptor.open(ep.protocol(), ec);
    if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor.bind(ep, ec);
    if (ec == net::error::address_in_use)
      throw ListenError("port " + std::to_string(opts.port) + " on " + opts.bind +
                        " is taken (address already in use): another bridge or program listens there");
    if (!ec) acceptor.listen(net::socket_base::max_listen_connections, ec);
    if (ec) throw ListenError("cannot listen on " + where + ": " + ec.message());
  }

  void accept() {
    acceptor.async_accept([self = shared_from_this()](boost::system::error_code ec, tcp::socket s) {
      if (ec) {
        if (ec != net::error::operation_aborted) self->accept();
        return;
      }
      self->on_connection(std::move(s));
      self->accept();
    });
  }

  // A plain HTTP request first: an upgrade to the protocol, or a page.
  void on_connection(tcp::socket s) {
    auto c = std::make_shared<Client>(std::move(s));
    boost::system::error_code ec;
    const auto remote = beast::get_lowest_layer(c->ws).socket().remote_endpoint(ec);
    c->peer = ec ? "?" : remote.address().to_string() + ":" + std::to_string(remote.port());
    beast::get_lowest_layer(c->ws).expires_after(std::chrono::seconds(30));
    auto req = std::make_shared<http::request<http::string_body>>();
    auto parser_buffer = std::make_shared<beast::flat_buffer>();
    http::async_read(beast::get_lowest_layer(c->ws), *parser_buffer, *req,
                     [self = shared_from_this(), c, req, parser_buffer](boost::system::error_code ec2, std::size_t) {
                       if (ec2) {
                         std::lock_guard<std::mutex> lock(self->mutex);
                         ++self->refused;
                         return;  // not HTTP at all: dropped
                       }
                       self->on_request(c, *req, std::move(*parser_buffer));
                     });
  }

  void respond(const ClientPtr& c, http::status status, const std::string& type, std::string body, int version,
               bool keep_alive = false) {
    auto res = std::make_shared<http::response<http::string_body>>(status, version);
    res->set(http::field::server, "sbnav-bridge");
    res->set(http::field::content_type, type);
    res->keep_alive(keep_alive);
    res->body() = std::move(body);
    res->prepare_payload();
    http::async_write(beast::get_lowest_layer(c->ws), *res, [c, res](boost::system::error_code, std::size_t) {
      boost::system::error_code ignored;
      beast::get_lowest_layer(c->ws).socket().shutdown(tcp::socket::shutdown_send, ignored);
    });
  }

  void on_request(const ClientPtr& c, const http::request<http::string_body>& req, beast::flat_buffer) {
    if (!websocket::is_upgrade(req)) {
      std::string target(req.target());
      if (const auto q = target.find('?'); q != std::string::npos) target.resize(q);
      const auto page = opts.pages.find(target);
      if (req.method() == http::verb::get && page != opts.pages.end())
        return respond(c, http::status::ok, page->second.first, page->second.second, req.version());
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++refused;
      }
      return respond(c, http::status::not_found, "text/plain", "not found: this is a Foxglove WebSocket server (" +
                                                                   std::string(kSubprotocol) + ")\n",
                     req.version());
    }
    const std::string proto(kSubprotocol);
    std::string refusal;
    http::status why = http::status::bad_request;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!offers(req[http::field::sec_websocket_protocol], proto)) {
        refusal = "the client must offer the WebSocket subprotocol " + proto + "\n";
      } else if (static_cast<int>(clients.size()) >= opts.max_clients) {
        refusal = "too many clients (max_clients " + std::to_string(opts.max_clients) + ")\n";
        why = http::status::service_unavailable;
      }
      if (!refusal.empty()) ++refused;
    }
    if (!refusal.empty()) {
      spdlog::warn("bridge: refused {}: {}", c->peer, refusal.substr(0, refusal.size() - 1));
      return respond(c, why, "text/plain", refusal, req.version());
    }
    beast::get_lowest_layer(c->ws).expires_never();
    c->ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    c->ws.set_option(websocket::stream_base::decorator([proto](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, proto);
      res.set(http::field::server, "sbnav-bridge");
    }));
    c->ws.read_message_max(opts.max_request_bytes);
    c->ws.auto_fragment(false);
    {
      // Counted from the upgrade on, so that max_clients holds during handshakes too.
      std::lock_guard<std::mutex> lock(mutex);
      c->queue = std::make_unique<ClientQueue>(opts.queue);
      c->stats.peer = c->peer;
      clients.push_back(c);
    }
    c->ws.async_accept(req, [self = shared_from_this(), c](boost::system::error_code ec) {
      if (ec) return self->drop(c, "handshake: " + ec.message(), true);
      {
        std::lock_guard<std::mutex> lock(self->mutex);
        c->open = true;
        ++self->clients_total;
        c->queue->push_control(server_info_json(self->opts.name, {}, self->session_id, self->opts.metadata));
        c->queue->push_control(advertise_json(self->channels.all()));
      }
      spdlog::info("bridge: client {} connected", c->peer);
      self->flush(c);
      self->read(c);
    });
  }

  void read(const ClientPtr& c) {
    c->ws.async_read(c->read_buffer, [self = shared_from_this(), c](boost::system::error_code ec, std::size_t) {
      if (ec) {
        if (ec == websocket::error::closed) return self->drop(c, "closed by the client", false);
        if (ec == websocket::error::message_too_big)
          return self->drop(c, "frame larger than max_request_bytes (" + std::to_string(self->opts.max_request_bytes) +
                                   "): closed with 1009",
                            true);
        return self->drop(c, ec.message(), ec != net::error::operation_aborted);
      }
      const auto data = c->read_buffer.data();
      const auto* bytes = static_cast<const std::uint8_t*>(data.data());
      const ClientRequest r = c->ws.got_text()
                                  ? parse_client_text(std::string_view(reinterpret_cast<const char*>(bytes), data.size()))
                                  : parse_client_binary(bytes, data.size());
      c->read_buffer.consume(c->read_buffer.size());
      bool changed = false;
      {
        std::lock_guard<std::mutex> lock(self->mutex);
        const Session::Outcome o = c->session.apply(r, self->channels);
        changed = !o.subscribed.empty() || !o.unsubscribed.empty();
        for (const ChannelId ch : o.unsubscribed) c->queue->drop_channel(ch);
        for (const auto& [level, message] : o.statuses) {
          c->queue->push_control(status_json(level, message));
          ++c->stats.requests_rejected;
          ++self->requests_rejected;
        }
        c->stats.subscriptions = c->session.size();
      }
      self->flush(c);
      if (changed && self->on_subscriptions) self->on_subscriptions();
      self->read(c);
    });
  }

  // On the io thread: sends the next queued frame unless one is being sent.
  void flush(const ClientPtr& c) {
    std::unique_lock<std::mutex> lock(mutex);
    c->wake_posted = false;
    if (!c->open || c->writing || c->gone) return;
    if (!c->queue->pop(c->current)) {
      if (c->closing) {
        c->open = false;
        lock.unlock();
        c->ws.async_close(websocket::close_code::normal, [c](boost::system::error_code) {
          beast::get_lowest_layer(c->ws).close();
        });
      }
      return;
    }
    c->writing = true;
    const bool text = c->current.text;
    lock.unlock();
    auto done = [self = shared_from_this(), c, text](boost::system::error_code ec, std::size_t) {
      {
        std::lock_guard<std::mutex> l(self->mutex);
        c->writing = false;
        c->current.payload.reset();
        if (!ec && !text) ++c->stats.sent;
      }
      if (ec) return self->drop(c, "write: " + ec.message(), ec != net::error::operation_aborted);
      self->flush(c);
    };
    if (text) {
      c->ws.text(true);
      c->ws.async_write(net::buffer(c->current.json), std::move(done));
    } else {
      c->header = message_data_header(c->current.subscription, c->current.receive_ns);
      c->ws.binary(true);
      const std::array<net::const_buffer, 2> bufs{net::buffer(c->header), net::buffer(*c->current.payload)};
      c->ws.async_write(bufs, std::move(done));
    }
  }

  // Caller holds the mutex.
  void wake(const ClientPtr& c) {
    if (!c->open || c->writing || c->wake_posted) return;
    c->wake_posted = true;
    net::post(io, [self = shared_from_this(), c] { self->flush(c); });
  }

  void drop(const ClientPtr& c, const std::string& why, bool error) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (c->gone) return;
      c->gone = true;
      c->open = false;
      clients.remove(c);
      closed_sent += c->stats.sent;
      closed_dropped += c->queue ? c->queue->dropped() : 0;
      if (error) ++closed_by_error;
    }
    if (error) spdlog::warn("bridge: client {} dropped: {}", c->peer, why);
    else spdlog::info("bridge: client {} {}", c->peer, why);
    boost::system::error_code ignored;
    beast::get_lowest_layer(c->ws).socket().close(ignored);
    if (on_subscriptions) on_subscriptions();
  }

  ServerOptions opts;
  net::io_context io;
  tcp::acceptor acceptor;
  std::thread thread;
  std::function<void()> on_subscriptions;
  std::string session_id;

  mutable std::mutex mutex;
  ChannelTable channels;
  std::list<ClientPtr> clients;
  std::uint64_t clients_total = 0, refused = 0, closed_sent = 0, closed_dropped = 0, requests_rejected = 0,
                closed_by_error = 0;
  bool started = false, stopped = false;
};

Server::Server(ServerOptions options) : impl_(std::make_shared<Impl>(std::move(options))) {
  impl_->listen();
  port_ = impl_->acceptor.local_endpoint().port();
  impl_->session_id = std::to_string(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

Server::~Server() { stop(0); }

void Server::start(std::function<void()> on_subscriptions) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->started) return;
  impl_->started = true;
  impl_->on_subscriptions = std::move(on_subscriptions);
  impl_->accept();
  impl_->thread = std::thread([impl = impl_] { impl->io.run(); });
}

void Server::stop(int drain_ms) {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->stopped) return;
    impl_->stopped = true;
    if (!impl_->started) return;
  }
  net::post(impl_->io, [impl = impl_] {
    boost::system::error_code ignored;
    impl->acceptor.close(ignored);
  });
  // Let the clients have what is queued, then close each one normally when its queue is empty.
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(drain_ms);
  for (;;) {
    bool busy = false;
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      for (const auto& c : impl_->clients) busy = busy || (c->open && (c->writing || !c->queue->empty()));
    }
    if (!busy || std::chrono::steady_clock::now() >= until) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    for (const auto& c : impl_->clients) {
      c->closing = true;
      impl_->wake(c);
    }
  }
  const auto close_until = std::chrono::steady_clock::now() + std::chrono::milliseconds(std::min(drain_ms, 1000));
  for (;;) {
    bool any = false;
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      for (const auto& c : impl_->clients) any = any || c->open;
    }
    if (!any || std::chrono::steady_clock::now() >= close_until) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // A client that never reads cannot be closed politely: its socket is closed under it.
  net::post(impl_->io, [impl = impl_] {
    std::list<Impl::ClientPtr> left;
    {
      std::lock_guard<std::mutex> lock(impl->mutex);
      left = impl->clients;
    }
    for (const auto& c : left) {
      boost::system::error_code ignored;
      beast::get_lowest_layer(c->ws).socket().close(ignored);
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(drain_ms > 0 ? 50 : 0));
  impl_->io.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
  // The io thread is gone: close what is left here and let the aborted handlers finish, so that
  // they release the clients (and their sockets) they hold.
  {
    boost::system::error_code ignored;
    impl_->acceptor.close(ignored);
    std::list<Impl::ClientPtr> left;
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      left = impl_->clients;
    }
    for (const auto& c : left) beast::get_lowest_layer(c->ws).socket().close(ignored);
  }
  impl_->io.restart();
  impl_->io.run_for(std::chrono::milliseconds(200));
}

ChannelId Server::advertise(const Channel& c) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (const Channel* old = impl_->channels.find(c.topic)) {
    if (*old == c) return old->id;
    const ChannelId id = old->id;  // the topic's schema changed: the old channel goes first
    impl_->channels.remove(c.topic);
    for (const auto& cl : impl_->clients) {
      cl->session.drop_channel(id);
      cl->queue->drop_channel(id);
      cl->queue->push_control(unadvertise_json({id}));
      impl_->wake(cl);
    }
  }
  const auto added = impl_->channels.add(c);
  const Channel& ch = *added;
  for (const auto& cl : impl_->clients) {
    cl->queue->push_control(advertise_json({ch}));
    impl_->wake(cl);
  }
  return ch.id;
}

void Server::unadvertise(const std::string& topic) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const auto id = impl_->channels.remove(topic);
  if (!id) return;
  for (const auto& cl : impl_->clients) {
    cl->session.drop_channel(*id);
    cl->queue->drop_channel(*id);
    cl->queue->push_control(unadvertise_json({*id}));
    cl->stats.subscriptions = cl->session.size();
    impl_->wake(cl);
  }
}

void Server::publish(ChannelId channel, std::uint64_t receive_ns, const Payload& payload) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  for (const auto& cl : impl_->clients) {
    if (!cl->open) continue;
    const auto sub = cl->session.subscription(channel);
    if (!sub) continue;
    Outgoing o;
    o.channel = channel;
    o.subscription = *sub;
    o.receive_ns = receive_ns;
    o.payload = payload;
    cl->queue->push_data(std::move(o));
    impl_->wake(cl);
  }
}

void Server::broadcast_status(StatusLevel level, const std::string& message) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  for (const auto& cl : impl_->clients) {
    cl->queue->push_control(status_json(level, message));
    impl_->wake(cl);
  }
}

int Server::subscribers(ChannelId channel) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  int n = 0;
  for (const auto& cl : impl_->clients) n += cl->open && cl->session.subscription(channel) ? 1 : 0;
  return n;
}

ServerStats Server::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  ServerStats s;
  s.clients_total = impl_->clients_total;
  s.refused = impl_->refused;
  s.requests_rejected = impl_->requests_rejected;
  s.closed_by_error = impl_->closed_by_error;
  s.dropped = impl_->closed_dropped;
  s.sent = impl_->closed_sent;
  for (const auto& cl : impl_->clients) {
    ClientStats c = cl->stats;
    c.dropped = cl->queue->dropped();
    c.queued = cl->queue->data_messages();
    s.dropped += c.dropped;
    s.sent += c.sent;
    s.clients.push_back(c);
  }
  return s;
}

}  // namespace sbnav::bridge
