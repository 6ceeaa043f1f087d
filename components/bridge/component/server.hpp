#pragma once
/// @file
/// The bridge's WebSocket server (Boost.Beast on Boost.Asio): one io thread of its own serves
/// every client. Other threads (the DDS listeners) call publish(), which only appends to the
/// clients' bounded queues and posts a wake-up to the io thread; it never waits for a socket.
/// A client that reads slowly loses its own oldest messages (counted), nobody else's.
///
/// Plain HTTP requests that are not an upgrade get the pages given in the options (the live
/// map), or 404. A client must offer the subprotocol foxglove.websocket.v1.

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sbnav/bridge/client_queue.hpp"
#include "sbnav/bridge/protocol.hpp"

namespace sbnav::bridge {

/// The port cannot be listened on (taken, or a bad address).
class ListenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ServerOptions {
  std::string bind = "0.0.0.0";
  std::uint16_t port = 8765;  ///< 0: any free port (see Server::port())
  int max_clients = 16;
  QueueLimits queue;
  /// Largest frame a client may send (bytes); a larger one closes the connection (1009).
  std::size_t max_request_bytes = 65536;
  std::string name = "sbnav bridge";
  nlohmann::json metadata = nlohmann::json::object();
  /// Served over plain HTTP GET: path -> (content type, body).
  std::map<std::string, std::pair<std::string, std::string>> pages;
};

struct ClientStats {
  std::string peer;
  std::uint64_t sent = 0, dropped = 0, requests_rejected = 0;
  std::size_t queued = 0, subscriptions = 0;
};

struct ServerStats {
  std::vector<ClientStats> clients;  ///< connected now
  std::uint64_t clients_total = 0;   ///< accepted since the start
  std::uint64_t refused = 0;         ///< connections refused (too many, no subprotocol, not WebSocket)
  std::uint64_t dropped = 0;         ///< data messages dropped for slow clients, closed ones included
  std::uint64_t sent = 0;            ///< data messages sent, closed clients included
  std::uint64_t requests_rejected = 0;
  std::uint64_t closed_by_error = 0;  ///< connections that ended on an error (bad frame, reset, oversize)
};

class Server {
 public:
  /// Listens at once; throws ListenError naming the address and the reason. Nothing is
  /// accepted until start().
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Starts the io thread. `on_subscriptions` is called on it whenever a client subscribed,
  /// unsubscribed or went away.
  void start(std::function<void()> on_subscriptions = {});
  /// Sends what is queued (up to `drain_ms`), closes every connection and stops the io thread.
  /// Idempotent.
  void stop(int drain_ms = 3000);
  std::uint16_t port() const { return port_; }

  /// Advertises a channel to every client (and to later ones); returns its id. The same
  /// channel again gives the same id and sends nothing.
  ChannelId advertise(const Channel& c);
  /// The channel of `topic` goes away: unadvertised, its subscriptions end.
  void unadvertise(const std::string& topic);
  /// Queues a message for every client subscribed to `channel`.
  void publish(ChannelId channel, std::uint64_t receive_ns, const Payload& payload);
  /// A status message to every client (problems of the bridge itself).
  void broadcast_status(StatusLevel level, const std::string& message);

  /// How many clients are subscribed to `channel` now.
  int subscribers(ChannelId channel) const;
  /// Whether any client is subscribed to `channel` (a cheap test before encoding a message).
  bool wanted(ChannelId channel) const { return subscribers(channel) > 0; }
  ServerStats stats() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
  std::uint16_t port_ = 0;
};

}  // namespace sbnav::bridge
