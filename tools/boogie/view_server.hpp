// `boogie view`'s web server: the bundled viewer page and one run's replay, on 127.0.0.1 only,
// served by httplib's threads until stop(). Apart from the command so that a unit test (under
// TSan too) can run it against several clients at once.
#pragma once

#include <filesystem>
#include <future>
#include <memory>
#include <string>

namespace httplib {
class Server;
}

namespace boogie::cli {

class ViewServer {
 public:
  /// Serves the files under `page_dir` and GET /replay.json = `replay_json` on 127.0.0.1:`port`
  /// (0: any free port), answering from its own threads once constructed. Throws
  /// std::runtime_error naming the problem: no page, or the port cannot be bound.
  ViewServer(const std::filesystem::path& page_dir, std::string replay_json, int port);
  ~ViewServer();  ///< stops
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  /// The port it listens on.
  int port() const { return port_; }
  /// Stops accepting and answering; returns once its threads have ended. Idempotent.
  void stop();

 private:
  std::string json_;
  std::unique_ptr<httplib::Server> server_;
  int port_ = -1;
  std::future<bool> served_;
};

}  // namespace boogie::cli
