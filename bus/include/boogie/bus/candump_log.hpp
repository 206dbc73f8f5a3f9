// One bus's candump log file ("(seconds.micro) iface id#data", port.hpp's candump_line), written
// through PATH.tmp and renamed into place by close(): a run that fails leaves no half-written log.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "boogie/common/can/frame.hpp"

namespace boogie::bus {

class CandumpLog {
 public:
  /// Opens `path`.tmp; throws std::runtime_error naming it if it cannot be written.
  CandumpLog(const std::string& path, const std::string& iface);
  ~CandumpLog();  ///< not closed: the temporary is removed
  CandumpLog(const CandumpLog&) = delete;
  CandumpLog& operator=(const CandumpLog&) = delete;

  void write(const can::Frame& f, std::uint64_t t_ns);
  /// Renames the log into place; returns the frames written. Throws std::runtime_error if it cannot.
  std::uint64_t close();

 private:
  std::string path_;
  std::string iface_;
  std::FILE* file_ = nullptr;
  std::uint64_t lines_ = 0;
};

}  // namespace boogie::bus
