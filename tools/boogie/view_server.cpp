#include "view_server.hpp"

#include <sys/socket.h>

#include <chrono>
#include <stdexcept>

#include <httplib.h>

namespace boogie::cli {

ViewServer::ViewServer(const std::filesystem::path& page_dir, std::string replay_json, int port)
    : json_(std::move(replay_json)), server_(std::make_unique<httplib::Server>()) {
  if (!std::filesystem::is_regular_file(page_dir / "index.html")) {
    throw std::runtime_error("the viewer page is not built: no '" + (page_dir / "index.html").string() + "' (build the boogie target)");
  }
  httplib::Server& server = *server_;
  // httplib's default sets SO_REUSEPORT, with which a second server binds a port in use and the
  // two share its connections; SO_REUSEADDR alone only lets a restart rebind at once.
  server.set_socket_options([](socket_t sock) {
    const int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  // ES modules are refused by the browser under any other type.
  server.set_file_extension_and_mimetype_mapping("js", "text/javascript");
  if (!server.set_mount_point("/", page_dir.string())) throw std::runtime_error("cannot serve '" + page_dir.string() + "'");
  server.Get("/replay.json", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(json_, "application/json");
  });
  const std::string host = "127.0.0.1";
  port_ = port == 0 ? server.bind_to_any_port(host) : (server.bind_to_port(host, port) ? port : -1);
  if (port_ <= 0) {
    throw std::runtime_error("cannot listen on " + host + ":" + std::to_string(port) + " (in use? --port 0 takes a free one)");
  }
  served_ = std::async(std::launch::async, [&server] { return server.listen_after_bind(); });
}

ViewServer::~ViewServer() { stop(); }

void ViewServer::stop() {
  if (!served_.valid()) return;
  // stop() acts once the accept loop runs; a stop right after the bind can come before it.
  do {
    server_->stop();
  } while (served_.wait_for(std::chrono::milliseconds(10)) != std::future_status::ready);
  served_.get();
}

}  // namespace boogie::cli
