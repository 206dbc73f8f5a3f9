#include "boogie/telemetry/lcm_log.hpp"

#include <lcm/lcm-cpp.hpp>

namespace boogie::telemetry {

LcmLogWriter::LcmLogWriter(std::filesystem::path path) : path_(std::move(path)) {
  temp_ = path_;
  temp_ += ".tmp";
  log_ = std::make_unique<lcm::LogFile>(temp_.string(), "w");
  if (!log_->good()) throw std::runtime_error("cannot write the LCM log " + temp_.string());
}

LcmLogWriter::~LcmLogWriter() {
  if (!log_) return;
  log_.reset();
  std::error_code ec;
  std::filesystem::remove(temp_, ec);
}

void LcmLogWriter::write(const std::string& channel, std::int64_t utime) {
  lcm::LogEvent event{};
  event.eventnum = static_cast<std::int64_t>(events_);
  event.timestamp = utime;
  event.channel = channel;
  event.datalen = static_cast<std::int32_t>(buffer_.size());
  event.data = buffer_.data();
  if (log_ == nullptr || log_->writeEvent(&event) != 0) throw std::runtime_error("cannot write the LCM log " + temp_.string());
  ++events_;
}

void LcmLogWriter::commit() {
  if (!log_) throw std::logic_error("LcmLogWriter::commit called twice");
  log_.reset();  // closes the file
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  if (ec) throw std::runtime_error("cannot rename " + temp_.string() + " to " + path_.string() + ": " + ec.message());
}

}  // namespace boogie::telemetry
