#include "boogie/io/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace boogie::io {

std::string write_error(const std::filesystem::path& path, const std::string& reason) {
  return "cannot write '" + path.string() + "': " + reason;
}

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  if (path_.empty()) throw std::runtime_error("cannot write '': empty path");
  if (std::filesystem::is_directory(path_)) throw std::runtime_error(write_error(path_, "is a directory"));
  temp_ = path_;
  temp_ += ".tmp." + std::to_string(::getpid());
  file_ = std::fopen(temp_.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error(write_error(path_, std::strerror(errno)));
}

AtomicFile::~AtomicFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
  }
}

void AtomicFile::write(std::string_view text) {
  if (file_ == nullptr) throw std::runtime_error(write_error(path_, "file already closed"));
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
    throw std::runtime_error(write_error(path_, std::strerror(errno)));
  }
}

void AtomicFile::release_handle() {
  if (file_ != nullptr && std::fclose(file_) != 0) {
    file_ = nullptr;
    throw std::runtime_error(write_error(path_, std::strerror(errno)));
  }
  file_ = nullptr;
}

void AtomicFile::commit() {
  if (file_ != nullptr) {
    const bool ok = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
    const int err = errno;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok || !closed) throw std::runtime_error(write_error(path_, std::strerror(ok ? errno : err)));
  }
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  if (ec) throw std::runtime_error(write_error(path_, ec.message()));
  committed_ = true;
}

}  // namespace boogie::io
