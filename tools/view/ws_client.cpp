// websocketpp client, standalone asio; compiled as C++17 (see ws_server.hpp).
// ASIO_STANDALONE comes from CMake. asio's scheduler trips GCC 12's
// -Wnull-dereference after inlining, in /usr/include, where the system-header
// exemption no longer applies at that stage: off for this file.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include "pomnet/view/ws_client.hpp"

#include <atomic>
#include <future>
#include <thread>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

namespace pomnet::view {

using Client = websocketpp::client<websocketpp::config::asio_client>;

struct WsClient::Impl {
  Handlers handlers;
  Client client;
  websocketpp::connection_hdl hdl;
  std::thread thread;
  std::atomic<bool> is_open{false};
  bool stalled = false;
};

WsClient::WsClient(Handlers handlers) : impl_(std::make_unique<Impl>()) {
  impl_->handlers = std::move(handlers);
  auto& c = impl_->client;
  c.clear_access_channels(websocketpp::log::alevel::all);
  c.clear_error_channels(websocketpp::log::elevel::all);
  c.init_asio();
  c.start_perpetual();
  impl_->thread = std::thread([this] {
    try {
      impl_->client.run();
    } catch (const std::exception&) {
    }
  });
}

WsClient::~WsClient() {
  auto& m = *impl_;
  if (!m.stalled) {
    m.client.stop_perpetual();
    if (m.is_open.load()) {
      asio::post(m.client.get_io_service(), [&m] {
        websocketpp::lib::error_code ec;
        m.client.close(m.hdl, websocketpp::close::status::normal, "", ec);
      });
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    m.client.stop();
  }
  if (m.thread.joinable()) m.thread.join();
}

bool WsClient::connect(const std::string& url, std::chrono::milliseconds timeout,
                       std::string* error) {
  auto& m = *impl_;
  auto opened = std::make_shared<std::promise<std::string>>();
  auto done = std::make_shared<std::atomic<bool>>(false);
  websocketpp::lib::error_code ec;
  auto con = m.client.get_connection(url, ec);
  if (ec) {
    if (error) *error = ec.message();
    return false;
  }
  con->add_subprotocol("foxglove.websocket.v1", ec);
  con->set_open_handler([&m, opened, done](websocketpp::connection_hdl) {
    m.is_open.store(true);
    if (!done->exchange(true)) opened->set_value("");
  });
  con->set_fail_handler([&m, opened, done](websocketpp::connection_hdl h) {
    auto c = m.client.get_con_from_hdl(h);
    if (!done->exchange(true)) opened->set_value("connection failed: " + c->get_ec().message());
  });
  con->set_close_handler([&m](websocketpp::connection_hdl) { m.is_open.store(false); });
  con->set_message_handler([&m](websocketpp::connection_hdl, Client::message_ptr msg) {
    if (msg->get_opcode() == websocketpp::frame::opcode::text) {
      if (m.handlers.text) m.handlers.text(msg->get_payload());
    } else if (m.handlers.binary) {
      m.handlers.binary(msg->get_payload());
    }
  });
  m.hdl = con->get_handle();
  m.client.connect(con);
  auto f = opened->get_future();
  if (f.wait_for(timeout) != std::future_status::ready) {
    if (error) *error = "not open after " + std::to_string(timeout.count()) + " ms";
    return false;
  }
  const std::string e = f.get();
  if (!e.empty()) {
    if (error) *error = e;
    return false;
  }
  return true;
}

void WsClient::send_text(const std::string& text) {
  auto& m = *impl_;
  asio::post(m.client.get_io_service(), [&m, text] {
    websocketpp::lib::error_code ec;
    m.client.send(m.hdl, text, websocketpp::frame::opcode::text, ec);
  });
}

void WsClient::stall() {
  auto& m = *impl_;
  if (m.stalled) return;
  m.stalled = true;
  m.client.stop();  // the io loop ends; nobody reads the socket any more
  if (m.thread.joinable()) m.thread.join();
}

bool WsClient::open() const { return impl_->is_open.load(); }

}  // namespace pomnet::view
