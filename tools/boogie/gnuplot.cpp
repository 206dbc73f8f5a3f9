#include "gnuplot.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "boogie/io/atomic_file.hpp"

extern char** environ;

namespace boogie::cli {

std::string gnuplot_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out + "'";
}

void run_gnuplot(const std::string& script) {
  const std::filesystem::path script_path =
      std::filesystem::temp_directory_path() / ("boogie-plot-" + std::to_string(::getpid()) + ".gp");
  {
    io::AtomicFile file(script_path);
    file.write(script);
    file.commit();
  }
  char arg0[] = "gnuplot";
  std::string script_arg = script_path.string();
  char* argv[] = {arg0, script_arg.data(), nullptr};
  pid_t pid = 0;
  const int spawn_error = ::posix_spawnp(&pid, "gnuplot", nullptr, nullptr, argv, environ);
  if (spawn_error != 0) {
    std::filesystem::remove(script_path);
    throw std::runtime_error(std::string("cannot run gnuplot: ") + std::strerror(spawn_error) +
                             " (install it with tools/scripts/install-deps.sh)");
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::filesystem::remove(script_path);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("gnuplot failed (status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
}

}  // namespace boogie::cli
