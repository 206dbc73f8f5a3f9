#include "boogie/telemetry/lcm_log_reader.hpp"

#include <fstream>
#include <iterator>
#include <stdexcept>

namespace boogie::telemetry {

namespace {

constexpr std::uint32_t kSync = 0xEDA1DA01U;
constexpr std::size_t kHeader = 8 + 8 + 4 + 4;  // after the sync word: event number, timestamp, lengths

std::uint64_t big_endian(const char* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v = (v << 8) | static_cast<std::uint8_t>(p[i]);
  return v;
}

}  // namespace

const LcmLogEvent* LcmLogReader::next() {
  // The sync word, wherever it is (the first event's: each later one must follow its event at
  // once): LCM's reader shifts bytes in until the last four are it.
  std::uint32_t word = 0;
  std::size_t seen = 0;
  while (at_ < bytes_.size()) {
    word = (word << 8) | static_cast<std::uint8_t>(bytes_[at_++]);
    if (++seen >= 4 && word == kSync) break;
  }
  if (seen < 4 || word != kSync) return end();
  if (bytes_.size() - at_ < kHeader) return end();
  const char* h = bytes_.data() + at_;
  event_.eventnum = static_cast<std::int64_t>(big_endian(h, 8));
  event_.timestamp = static_cast<std::int64_t>(big_endian(h + 8, 8));
  const auto channel_len = static_cast<std::int32_t>(static_cast<std::uint32_t>(big_endian(h + 16, 4)));
  const auto data_len = static_cast<std::int32_t>(static_cast<std::uint32_t>(big_endian(h + 20, 4)));
  at_ += kHeader;
  if (channel_len <= 0 || channel_len >= 1000 || data_len < 0) return end();
  const auto n_channel = static_cast<std::size_t>(channel_len);
  const auto n_data = static_cast<std::size_t>(data_len);
  if (bytes_.size() - at_ < n_channel || bytes_.size() - at_ - n_channel < n_data) return end();
  const std::size_t channel_at = at_;
  at_ += n_channel;
  const std::size_t data_at = at_;
  at_ += n_data;
  // LCM's reader wants the next event's sync word right after an event, if four bytes follow:
  // other bytes there and it drops the event it read, and stops.
  if (bytes_.size() - at_ >= 4 && big_endian(bytes_.data() + at_, 4) != kSync) return end();
  event_.channel.assign(bytes_.data() + channel_at, n_channel);
  event_.data = bytes_.data() + data_at;
  event_.datalen = data_len;
  return &event_;
}

const LcmLogEvent* LcmLogReader::end() {
  at_ = bytes_.size();  // LCM's reader does not resume after an event it could not read
  return nullptr;
}

std::string read_log_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the LCM log '" + path.string() + "'");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace boogie::telemetry
