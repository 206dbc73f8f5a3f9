#include "view_command.hpp"

#include <pthread.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "replay.hpp"
#include "view_server.hpp"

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
  Replay replay = make_replay(samples);
  if (replay.frames.empty()) {
    throw std::runtime_error("'" + log.string() + "' has no sample with the robot's pose and joint angles (a firmware's own log has none)");
  }
  const std::optional<plant::TerrainConfig> terrain = read_run_terrain(log);
  if (terrain && terrain->kind != plant::TerrainKind::kFlat) replay.terrain = terrain_grid(*terrain, replay.frames);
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
  ViewServer server(kPageDir, replay_json(o.dir), o.port);
  // The one line on stdout: the URL, and for scripts the sign that the server accepts.
  std::printf("boogie view: http://127.0.0.1:%d/\n", server.port());
  std::fflush(stdout);
  const int signal_number = stop.wait();
  server.stop();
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
