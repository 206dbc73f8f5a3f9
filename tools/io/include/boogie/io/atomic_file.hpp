// Files that appear whole or not at all: written to a temporary beside the target, then renamed
// over it. Whatever was at the path before survives any failure. Desktop only; throws
// std::runtime_error with a one-line message that names the path.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace boogie::io {

class AtomicFile {
 public:
  /// Opens the temporary; fails at once if the directory is not writable.
  explicit AtomicFile(std::filesystem::path path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// Removes the temporary if commit() was not reached.
  ~AtomicFile();

  void write(std::string_view text);
  /// Flushes, syncs and renames the temporary over the target.
  void commit();

  const std::filesystem::path& path() const { return path_; }
  /// The temporary's path, for tools that write the file themselves (e.g. gnuplot).
  const std::filesystem::path& temp_path() const { return temp_; }
  /// Closes our handle so another process may write temp_path(); commit() still renames it.
  void release_handle();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

/// "cannot write 'PATH': REASON" — the one-line error all writers use.
std::string write_error(const std::filesystem::path& path, const std::string& reason);

}  // namespace boogie::io
