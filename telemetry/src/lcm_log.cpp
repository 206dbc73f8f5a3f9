#include "boogie/telemetry/lcm_log.hpp"

#include <lcm/lcm-cpp.hpp>
#include <lcm/lcm.h>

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
  event.eventnum = static_cast<std::int64_t>(events());
  event.timestamp = utime;
  event.channel = channel;
  event.datalen = static_cast<std::int32_t>(buffer_.size());
  event.data = buffer_.data();
  if (log_ == nullptr || log_->writeEvent(&event) != 0) throw std::runtime_error("cannot write the LCM log " + temp_.string());
}

void LcmLogWriter::commit() {
  if (!log_) throw std::logic_error("LcmLogWriter::commit called twice");
  log_.reset();  // closes the file
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  if (ec) throw std::runtime_error("cannot rename " + temp_.string() + " to " + path_.string() + ": " + ec.message());
}

std::string live_url_problem(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return "live telemetry goes over udpm:// (LCM's UDP multicast), not '" + url + "'";
  bool ttl0 = false;
  for (std::size_t at = url.find('?'); at != std::string::npos && !ttl0; at = url.find('&', at + 1)) {
    ttl0 = url.compare(at + 1, 5, "ttl=0") == 0 && (at + 6 == url.size() || url[at + 6] == '&');
  }
  if (!ttl0) return "'" + url + "' must say ttl=0 (e.g. udpm://239.255.76.67:7667?ttl=0): live telemetry stays on this host";
  return "";
}

LcmLive::LcmLive(const std::string& url) : url_(url) {
  if (const std::string problem = live_url_problem(url); !problem.empty()) throw std::runtime_error(problem);
  lcm_ = lcm_create(url.c_str());
  if (lcm_ == nullptr) throw std::runtime_error("cannot open the LCM URL " + url);
}

LcmLive::~LcmLive() { lcm_destroy(lcm_); }

void LcmLive::write(const std::string& channel, std::int64_t) {
  if (lcm_publish(lcm_, channel.c_str(), buffer_.data(), static_cast<unsigned>(buffer_.size())) != 0) {
    throw std::runtime_error("cannot publish on " + url_);
  }
}

}  // namespace boogie::telemetry
