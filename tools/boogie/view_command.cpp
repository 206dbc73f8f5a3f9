#include "view_command.hpp"

#include <pthread.h>
#include <sys/socket.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>

#include <httplib.h>

#include "replay.hpp"

namespace boogie::cli {

namespace {

struct ViewOptions {
  std::string dir;
  int port = 8080;
};

/// Where the build put the bundled page (web/viewer/CMakeLists.txt).
constexpr const char* kPageDir = BOOGIE_VIEWER_DIR;

std::string replay_json(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw std::runtime_error("no such run directory '" + dir.string() + "'");
  const std::filesystem::path log = dir / "telemetry.lcmlog";
  if (!std::filesystem::is_regular_file(log)) {
    throw std::runtime_error("'" + dir.string() + "' holds no telemetry.lcmlog (boogie walk and boogie sim write one)");
  }
  const std::vector<RunSample> samples = read_run_samples(log);
  const Replay replay = make_replay(samples);
  if (replay.frames.empty()) {
    throw std::runtime_error("'" + log.string() + "' has no sample with the robot's pose and joint angles (a firmware's own log has none)");
  }
  std::fprintf(stderr, "boogie view: %s, %.3f s, %zu frames of %zu samples\n", log.string().c_str(), samples.back().t_s,
               replay.frames.size(), replay.samples);
  return to_json(replay).dump();
}

/// SIGINT and SIGTERM blocked for its lifetime, to be taken by wait(): blocked before the server
/// starts its threads, so that none of them receives one, and before the run is read, so that a
/// signal while it is read stops the server as soon as it is up, with the same exit 0.
class StopSignals {
 public:
  StopSignals() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, &old_);
  }
  ~StopSignals() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// The signal that came.
  int wait() const {
    int signal_number = 0;
    sigwait(&set_, &signal_number);
    return signal_number;
  }

 private:
  sigset_t set_;
  sigset_t old_;
};

void run(const ViewOptions& o) {
  const StopSignals stop;
  const std::string json = replay_json(o.dir);
  const std::filesystem::path page = kPageDir;
  if (!std::filesystem::is_regular_file(page / "index.html")) {
    throw std::runtime_error("the viewer page is not built: no '" + (page / "index.html").string() + "' (build the boogie target)");
  }

  httplib::Server server;
  // httplib's default sets SO_REUSEPORT, with which a second server binds a port in use and the
  // two share its connections; SO_REUSEADDR alone only lets a restart rebind at once.
  server.set_socket_options([](socket_t sock) {
    const int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  // ES modules are refused by the browser under any other type.
  server.set_file_extension_and_mimetype_mapping("js", "text/javascript");
  if (!server.set_mount_point("/", page.string())) throw std::runtime_error("cannot serve '" + page.string() + "'");
  server.Get("/replay.json", [&json](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(json, "application/json");
  });
  const std::string host = "127.0.0.1";
  const int port = o.port == 0 ? server.bind_to_any_port(host) : (server.bind_to_port(host, o.port) ? o.port : -1);
  if (port <= 0) {
    throw std::runtime_error("cannot listen on " + host + ":" + std::to_string(o.port) + " (in use? --port 0 takes a free one)");
  }
  auto served = std::async(std::launch::async, [&server] { return server.listen_after_bind(); });
  // The one line on stdout: the URL, and for scripts the sign that the server accepts.
  std::printf("boogie view: http://%s:%d/\n", host.c_str(), port);
  std::fflush(stdout);

  const int signal_number = stop.wait();
  // stop() acts once the accept loop runs; a signal right after the bind can come before it.
  do {
    server.stop();
  } while (served.wait_for(std::chrono::milliseconds(10)) != std::future_status::ready);
  std::fprintf(stderr, "boogie view: stopped by %s\n", signal_number == SIGINT ? "SIGINT" : "SIGTERM");
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto o = std::make_shared<ViewOptions>();
  CLI::App* cmd = app.add_subcommand(
      "view",
      "Replay a run in 3D in the browser: reads DIR/telemetry.lcmlog (written by boogie walk or\n"
      "boogie sim), serves the page on 127.0.0.1 and prints its URL as one line,\n"
      "'boogie view: http://127.0.0.1:PORT/'. The page animates the trunk and the 18 links (each\n"
      "coloured by its joint's |torque| against the 10 N.m limit), marks the feet in contact, draws\n"
      "the CG trail, and has play, pause, speed and a time scrub. Runs until Ctrl-C (SIGINT) or\n"
      "SIGTERM, then exits 0.");
  cmd->add_option("dir", o->dir, "the run's output directory DIR")->required();
  cmd->add_option("--port", o->port, "TCP port on 127.0.0.1; 0 takes any free port")->check(CLI::Range(0, 65535))->capture_default_str();
  cmd->callback([o] { run(*o); });
}

}  // namespace boogie::cli
