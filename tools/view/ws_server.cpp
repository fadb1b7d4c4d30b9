// websocketpp with standalone asio; compiled as C++17 (see ws_server.hpp).
// ASIO_STANDALONE comes from CMake. asio's scheduler trips GCC 12's
// -Wnull-dereference after inlining, in /usr/include, where the system-header
// exemption no longer applies at that stage: off for this file.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include "pomnet/view/ws_server.hpp"

#include <atomic>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace pomnet::view {
namespace {

using Server = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

}  // namespace

struct WsServer::Impl {
  struct Conn {
    Hdl hdl;
    SessionId session = 0;
    std::atomic<bool> pending{false};
    bool retry_scheduled = false;  // io thread only
  };

  WsServerOptions options;
  Handlers handlers;
  Server server;
  std::thread thread;
  std::map<Hdl, std::shared_ptr<Conn>, std::owner_less<Hdl>> conns;  // io thread only
  std::atomic<std::size_t> count{0};
  int port = 0;
  bool running = false;

  void wake(const std::weak_ptr<Conn>& weak) {
    auto c = weak.lock();
    if (!c || c->pending.exchange(true)) return;
    asio::post(server.get_io_service(), [this, weak] { pump(weak); });
  }

  void pump(const std::weak_ptr<Conn>& weak) {
    auto c = weak.lock();
    if (!c) return;
    c->pending.store(false);
    websocketpp::lib::error_code ec;
    auto con = server.get_con_from_hdl(c->hdl, ec);
    if (ec || con->get_state() != websocketpp::session::state::open) return;
    std::string frame;
    while (con->get_buffered_amount() < options.socket_high_water) {
      if (!handlers.next_frame(c->session, frame)) return;
      ec = con->send(frame.data(), frame.size(), websocketpp::frame::opcode::binary);
      if (ec) return;
    }
    // The socket is backed up: look again later.
    if (c->retry_scheduled) return;
    c->retry_scheduled = true;
    server.set_timer(static_cast<long>(options.retry.count()),
                     [this, weak](const websocketpp::lib::error_code& e) {
                       if (auto cc = weak.lock()) cc->retry_scheduled = false;
                       if (!e) pump(weak);
                     });
  }

  bool validate(Hdl hdl) {
    auto con = server.get_con_from_hdl(hdl);
    for (const auto& p : con->get_requested_subprotocols()) {
      if (p == options.subprotocol) {
        con->select_subprotocol(p);
        return true;
      }
    }
    con->set_status(websocketpp::http::status_code::bad_request);
    con->set_body("pomnet view speaks the WebSocket subprotocol " + options.subprotocol +
                  " only\n");
    return false;
  }

  void on_open(Hdl hdl) {
    auto c = std::make_shared<Conn>();
    c->hdl = hdl;
    std::weak_ptr<Conn> weak = c;
    c->session = handlers.open([this, weak] { wake(weak); });
    conns[hdl] = c;
    count.store(conns.size());
    auto con = server.get_con_from_hdl(hdl);
    for (const auto& t : handlers.greeting(c->session))
      con->send(t, websocketpp::frame::opcode::text);
    wake(weak);
  }

  void on_close(Hdl hdl) {
    const auto it = conns.find(hdl);
    if (it == conns.end()) return;
    handlers.close(it->second->session);
    conns.erase(it);
    count.store(conns.size());
  }

  void on_message(Hdl hdl, const Server::message_ptr& msg) {
    const auto it = conns.find(hdl);
    if (it == conns.end()) return;
    if (msg->get_opcode() != websocketpp::frame::opcode::text)
      return;  // no client binary ops offered
    websocketpp::lib::error_code ec;
    for (const auto& r : handlers.text(it->second->session, msg->get_payload()))
      server.send(hdl, r, websocketpp::frame::opcode::text, ec);
    wake(it->second);
  }

  void on_http(Hdl hdl) {
    auto con = server.get_con_from_hdl(hdl);
    const HttpResponse r = handlers.http(con->get_request().get_method(), con->get_resource());
    con->set_status(static_cast<websocketpp::http::status_code::value>(r.status));
    con->append_header("Content-Type", r.content_type);
    con->append_header("Cache-Control", "no-cache");
    con->set_body(r.body);
  }
};

WsServer::WsServer(WsServerOptions options, Handlers handlers) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->handlers = std::move(handlers);
}

WsServer::~WsServer() { stop(); }

void WsServer::start() {
  Impl& m = *impl_;
  m.server.clear_access_channels(websocketpp::log::alevel::all);
  // Quiet: what websocketpp reports (even as "fatal") is about one
  // connection, e.g. a client gone while a frame was being written.
  m.server.clear_error_channels(websocketpp::log::elevel::all);
  m.server.init_asio();
  m.server.set_reuse_addr(true);
  m.server.set_validate_handler([&m](Hdl h) { return m.validate(h); });
  m.server.set_open_handler([&m](Hdl h) { m.on_open(h); });
  m.server.set_close_handler([&m](Hdl h) { m.on_close(h); });
  m.server.set_fail_handler([&m](Hdl h) { m.on_close(h); });
  m.server.set_message_handler([&m](Hdl h, Server::message_ptr msg) { m.on_message(h, msg); });
  m.server.set_http_handler([&m](Hdl h) { m.on_http(h); });
  websocketpp::lib::error_code ec;
  const auto address = asio::ip::make_address(m.options.address, ec);
  if (ec) throw std::runtime_error("--listen: '" + m.options.address + "' is not an IP address");
  m.server.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(m.options.port)),
                  ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + m.options.address + ":" +
                             std::to_string(m.options.port) + ": " + ec.message());
  const auto local = m.server.get_local_endpoint(ec);
  m.port = ec ? m.options.port : local.port();
  m.server.start_accept(ec);
  if (ec) throw std::runtime_error("cannot accept on " + m.options.address + ": " + ec.message());
  m.running = true;
  m.thread = std::thread([&m] {
    try {
      m.server.run();
    } catch (const std::exception&) {
      // nothing may escape the thread; the server stops
    }
  });
}

int WsServer::port() const { return impl_->port; }

std::size_t WsServer::connections() const { return impl_->count.load(); }

void WsServer::stop() {
  Impl& m = *impl_;
  if (!m.running) return;
  m.running = false;
  asio::post(m.server.get_io_service(), [&m] {
    websocketpp::lib::error_code ec;
    m.server.stop_listening(ec);
    for (const auto& [hdl, c] : m.conns)
      m.server.close(hdl, websocketpp::close::status::going_away, "", ec);
  });
  // Closing handshakes get a moment; then the loop ends whatever is left.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
  for (const auto& [hdl, c] : m.conns) m.handlers.close(c->session);
  m.conns.clear();
  m.count.store(0);
}

}  // namespace pomnet::view
