// Runs the boogie executable and captures its exit status and output.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <sstream>
#include <string>
#include <unistd.h>

namespace boogie::test {

struct CliResult {
  int exit_code;
  std::string out;
  std::string err;
};

/// Runs `command` through the shell, stdout and stderr to separate temporary files.
inline CliResult run_shell(const std::string& command) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto out = dir / ("boogie-cli-" + std::to_string(::getpid()) + ".out");
  const auto err = dir / ("boogie-cli-" + std::to_string(::getpid()) + ".err");
  const std::string cmd = command + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  const auto slurp = [](const std::filesystem::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  CliResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

/// Runs `boogie ARGS`.
inline CliResult run_boogie(const std::string& args) { return run_shell(std::string(BOOGIE_EXE) + " " + args); }

inline int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n' ? 1 : 0;
  return n;
}

/// Entries of a directory (to show no temporary was left behind).
inline int count_entries(const std::filesystem::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

/// The whole content of a file.
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

/// A fresh empty directory under the system temp dir.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("boogie-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// One bad command line and a word its error message must contain.
struct BadInput {
  const char* args;
  const char* names;
};

/// Runs `boogie ARGS` with `placeholder` in ARGS replaced by `path`, in a directory holding one
/// file `kept`, and checks the bad-input contract: a non-zero exit, one line on stderr that
/// contains `names`, `kept` unchanged and nothing else left in the directory.
inline void expect_rejected(std::string args, const std::string& placeholder, const std::filesystem::path& path,
                            const std::filesystem::path& dir, const std::filesystem::path& kept, const std::string& names) {
  const std::string content = "kept from before\n";
  { std::ofstream(kept) << content; }
  const auto at = args.find(placeholder);
  if (at != std::string::npos) args.replace(at, placeholder.size(), path.string());
  const CliResult r = run_boogie(args);
  EXPECT_NE(r.exit_code, 0) << args;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
  EXPECT_EQ(slurp(kept), content);
  EXPECT_EQ(count_entries(dir), 1);  // no temporary left behind
}

}  // namespace boogie::test
