// Compiled as C++17 (backend/foxglove/CMakeLists.txt): websocketpp 0.8.2's
// headers are not valid C++20.
#include "backend/foxglove/ws_server.h"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <map>
#include <thread>

namespace s2c::foxglove {

namespace {
using Endpoint = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

// asio's own system category holds errno values but does not compare equal
// to std::errc: the same error in std::system_category.
std::error_code errno_code(const asio::error_code& ec) {
  return ec.category() == asio::system_category() ? std::error_code(ec.value(), std::system_category()) : ec;
}
}  // namespace

struct WsServer::Impl {
  WsOptions o;
  WsHandlers h;
  mutable Endpoint ep;  // get_con_from_hdl is not const
  std::thread io;
  std::map<int64_t, Hdl> conns;
  std::map<Hdl, int64_t, std::owner_less<Hdl>> ids;
  int64_t next_id = 1;
  uint16_t port = 0;  // bound, read once (the acceptor is the I/O thread's)
  bool stopping = false;
  std::unique_ptr<asio::steady_timer> grace;

  void log(const std::string& line) const {
    if (h.log) h.log(line);
  }

  Endpoint::connection_ptr con(int64_t id) const {
    auto it = conns.find(id);
    if (it == conns.end()) return nullptr;
    websocketpp::lib::error_code ec;
    auto c = ep.get_con_from_hdl(it->second, ec);
    return ec ? nullptr : c;
  }

  bool validate(Hdl hdl) {
    auto c = ep.get_con_from_hdl(hdl);
    for (const auto& p : c->get_requested_subprotocols())
      if (p == o.subprotocol) {
        c->select_subprotocol(p);
        return true;
      }
    log("refused a handshake from " + c->get_remote_endpoint() + ": it does not offer the subprotocol " +
        o.subprotocol);
    c->set_status(websocketpp::http::status_code::bad_request);
    return false;
  }

  void opened(Hdl hdl) {
    if (stopping) {
      websocketpp::lib::error_code ec;
      ep.close(hdl, websocketpp::close::status::going_away, "server stopping", ec);
      return;
    }
    const int64_t id = next_id++;
    conns[id] = hdl;
    ids[hdl] = id;
    if (h.open) h.open(id, ep.get_con_from_hdl(hdl)->get_remote_endpoint());
  }

  void closed(Hdl hdl) {
    auto it = ids.find(hdl);
    if (it == ids.end()) return;
    const int64_t id = it->second;
    ids.erase(it);
    conns.erase(id);
    std::string why = "disconnected";
    websocketpp::lib::error_code ec;
    auto c = ep.get_con_from_hdl(hdl, ec);
    if (!ec) {
      const auto code = c->get_remote_close_code();
      if (code != websocketpp::close::status::blank && code != websocketpp::close::status::no_status)
        why += " (close code " + std::to_string(code) + ")";
      else if (c->get_ec())
        why += " (" + c->get_ec().message() + ")";
    }
    if (h.close) h.close(id, why);
    if (stopping && conns.empty() && grace) grace->cancel();
  }

  void message(Hdl hdl, Endpoint::message_ptr msg) {
    auto it = ids.find(hdl);
    if (it == ids.end()) return;
    if (msg->get_opcode() == websocketpp::frame::opcode::text) {
      if (h.text) h.text(it->second, msg->get_payload());
    } else if (h.binary) {
      h.binary(it->second, msg->get_payload());
    }
  }

  bool send(int64_t id, const std::string& bytes, websocketpp::frame::opcode::value op) {
    auto it = conns.find(id);
    if (it == conns.end()) return false;
    websocketpp::lib::error_code ec;
    ep.send(it->second, bytes, op, ec);
    return !ec;
  }
};

WsServer::WsServer(const WsOptions& options, WsHandlers handlers) : impl_(std::make_unique<Impl>()) {
  Impl& k = *impl_;
  k.o = options;
  k.h = std::move(handlers);
  k.ep.clear_access_channels(websocketpp::log::alevel::all);
  k.ep.clear_error_channels(websocketpp::log::elevel::all);
  k.ep.init_asio();
  k.ep.set_reuse_addr(true);
  k.ep.set_max_message_size(k.o.max_message_bytes);
  k.ep.set_validate_handler([&k](Hdl hdl) { return k.validate(hdl); });
  k.ep.set_open_handler([&k](Hdl hdl) { k.opened(hdl); });
  k.ep.set_close_handler([&k](Hdl hdl) { k.closed(hdl); });
  k.ep.set_fail_handler([&k](Hdl hdl) {
    websocketpp::lib::error_code ec;
    auto c = k.ep.get_con_from_hdl(hdl, ec);
    if (!ec && !k.stopping) k.log("a handshake failed: " + c->get_ec().message());
  });
  k.ep.set_message_handler([&k](Hdl hdl, Endpoint::message_ptr m) { k.message(hdl, std::move(m)); });
  asio::error_code ec;
  const auto addr = asio::ip::make_address_v4(k.o.host, ec);
  if (ec) throw std::system_error(errno_code(ec), "address " + k.o.host);
  k.ep.listen(asio::ip::tcp::endpoint(addr, k.o.port), ec);
  if (ec) throw std::system_error(errno_code(ec), "listen on " + k.o.host + ":" + std::to_string(k.o.port));
  k.ep.start_accept(ec);
  if (ec) throw std::system_error(errno_code(ec), "accept on " + k.o.host + ":" + std::to_string(k.o.port));
  const auto bound = k.ep.get_local_endpoint(ec);
  if (ec) throw std::system_error(errno_code(ec), "the port bound on " + k.o.host);
  k.port = bound.port();
}

WsServer::~WsServer() { stop(0); }

uint16_t WsServer::port() const { return impl_->port; }

void WsServer::start() {
  Impl& k = *impl_;
  if (k.io.joinable() || k.stopping) return;
  k.io = std::thread([&k] {
    for (;;) {
      try {
        k.ep.run();
        return;
      } catch (const std::exception& e) {  // a handler threw: log it and serve on
        k.log(std::string("error in the WebSocket thread: ") + e.what());
      }
    }
  });
}

void WsServer::post(std::function<void()> fn) {
  asio::post(impl_->ep.get_io_service(), std::move(fn));
}

void WsServer::stop(int grace_ms) {
  Impl& k = *impl_;
  if (!k.io.joinable()) {
    if (!k.stopping) {
      k.stopping = true;
      asio::error_code ec;
      k.ep.stop_listening(ec);
    }
    return;
  }
  post([&k, grace_ms] {
    if (k.stopping) return;
    k.stopping = true;
    asio::error_code ec;
    k.ep.stop_listening(ec);
    for (auto& [id, hdl] : k.conns) k.ep.close(hdl, websocketpp::close::status::going_away, "server stopping", ec);
    if (k.conns.empty()) {
      k.ep.stop();
      return;
    }
    k.grace = std::make_unique<asio::steady_timer>(k.ep.get_io_service(), std::chrono::milliseconds(grace_ms));
    k.grace->async_wait([&k](const asio::error_code&) { k.ep.stop(); });
  });
  k.io.join();
}

bool WsServer::send_text(int64_t id, const std::string& text) {
  return impl_->send(id, text, websocketpp::frame::opcode::text);
}

bool WsServer::send_binary(int64_t id, const std::string& bytes) {
  return impl_->send(id, bytes, websocketpp::frame::opcode::binary);
}

size_t WsServer::buffered(int64_t id) const {
  auto c = impl_->con(id);
  return c ? c->get_buffered_amount() : 0;
}

void WsServer::close(int64_t id, const std::string& reason, bool policy) {
  auto it = impl_->conns.find(id);
  if (it == impl_->conns.end()) return;
  websocketpp::lib::error_code ec;
  // A close frame's reason holds at most 123 bytes.
  impl_->ep.close(it->second,
                  policy ? websocketpp::close::status::policy_violation : websocketpp::close::status::going_away,
                  reason.substr(0, 120), ec);
}

std::vector<int64_t> WsServer::connections() const {
  std::vector<int64_t> v;
  for (const auto& [id, hdl] : impl_->conns) v.push_back(id);
  return v;
}

}  // namespace s2c::foxglove
