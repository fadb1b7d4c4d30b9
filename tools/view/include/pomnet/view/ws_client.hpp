#pragma once
// A WebSocket client of the Foxglove protocol for the tests and the bench
// (websocketpp over standalone asio, its own thread; C++17 like
// ws_server.hpp). Frames arrive on that thread through the handlers.
// stall() stops the thread while the connection stays open: a client that
// has stopped reading.

#include <chrono>
#include <functional>
#include <memory>
#include <string>

namespace pomnet::view {

class WsClient {
 public:
  struct Handlers {
    std::function<void(const std::string&)> text;
    std::function<void(const std::string&)> binary;
  };
  explicit WsClient(Handlers handlers);
  ~WsClient();
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  // ws://host:port/ with subprotocol foxglove.websocket.v1; false (and
  // *error) when not open within the timeout.
  bool connect(const std::string& url, std::chrono::milliseconds timeout,
               std::string* error = nullptr);
  void send_text(const std::string& text);  // thread-safe
  // Stops reading: the thread ends, the socket stays open until destruction.
  void stall();
  bool open() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pomnet::view
