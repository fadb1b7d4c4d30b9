#pragma once
// The sockets of pomnet view: one TCP port that serves HTTP GETs (the web
// page, rooms.json) and WebSocket connections of the Foxglove protocol
// (subprotocol foxglove.websocket.v1; others are refused), with websocketpp
// over standalone asio, on one thread of its own.
//
// Back-pressure: after wake(), the server pulls frames with next_frame()
// only while the connection's unsent bytes stay under socket_high_water;
// past it, it tries again every retry period. A client that stops reading
// therefore leaves its frames in the bridge's bounded queue (where newest
// wins), never in an unbounded socket buffer, and never slows the caller of
// wake().
//
// C++17 on purpose: websocketpp 0.8 does not compile as C++20, so this
// header stays free of C++20 and of pomnet headers that need it.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pomnet::view {

struct HttpResponse {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

struct WsServerOptions {
  std::string address = "127.0.0.1";
  int port = 8765;                           // 0: any free port (see port())
  std::size_t socket_high_water = 1u << 20;  // bytes handed to a socket and not yet written
  std::chrono::milliseconds retry{10};
  std::string subprotocol = "foxglove.websocket.v1";
};

class WsServer {
 public:
  using SessionId = std::uint64_t;
  struct Handlers {
    // A client connected; wake is for later (thread-safe). Returns its session.
    std::function<SessionId(std::function<void()> wake)> open;
    std::function<std::vector<std::string>(SessionId)> greeting;  // texts sent first
    std::function<std::vector<std::string>(SessionId, const std::string&)> text;  // replies
    std::function<bool(SessionId, std::string&)> next_frame;                      // binary frames
    std::function<void(SessionId)> close;
    std::function<HttpResponse(const std::string& method, const std::string& resource)> http;
  };

  WsServer(WsServerOptions options, Handlers handlers);
  ~WsServer();  // stop()
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  // Listens and starts the thread; throws std::runtime_error naming the
  // address when the port cannot be had.
  void start();
  // The port listened on (the real one when options.port was 0).
  int port() const;
  // Closes every connection (close() is called for each), stops the thread.
  void stop();
  std::size_t connections() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pomnet::view
