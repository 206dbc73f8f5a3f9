#include "boogie/bus/candump_log.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "boogie/bus/port.hpp"

namespace boogie::bus {

CandumpLog::CandumpLog(const std::string& path, const std::string& iface) : path_(path), iface_(iface) {
  file_ = std::fopen((path_ + ".tmp").c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error("cannot write " + path_ + ".tmp: " + std::strerror(errno));
}

CandumpLog::~CandumpLog() {
  if (file_ == nullptr) return;
  std::fclose(file_);
  std::remove((path_ + ".tmp").c_str());
}

void CandumpLog::write(const can::Frame& f, std::uint64_t t_ns) {
  char line[kMaxCandumpLineHead + 64 + 2 * can::kFdMaxData];
  std::fwrite(line, 1, format_candump_line(line, f, t_ns, std::string_view(iface_).substr(0, 64)), file_);
  ++lines_;
}

std::uint64_t CandumpLog::close() {
  if (file_ == nullptr) return lines_;
  const bool written = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!written || std::rename((path_ + ".tmp").c_str(), path_.c_str()) != 0) {
    const int e = errno;
    std::remove((path_ + ".tmp").c_str());
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(e));
  }
  return lines_;
}

}  // namespace boogie::bus
