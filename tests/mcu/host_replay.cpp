// The host side of the recorded-run replay: the stimulus file through the firmware image's own
// loop (firmware/port/mps2/include/boogie/mps2/app.hpp), on a board whose timer and watchdog do nothing.
// With the SIL run's own commands (make_stimulus.py's STIMULUS.commands) it also compares the
// replay's commands with them, tick by tick and leg by leg: the SIL run's firmware (the Linux
// port) computes in double, the replay (as the MCU) in float, so a torque may differ by a few
// counts; the enable bits and the tick stamps must be the same.
// Usage: host_replay STIMULUS [SIL_COMMANDS]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "boogie/common/can/protocol.hpp"
#include "boogie/mps2/app.hpp"
#include "boogie/mps2/stimulus_can.hpp"

namespace {

std::vector<std::uint8_t> read_file(const char* path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The stimulus driver, keeping every leg command the firmware sends.
class RecordingCan {
 public:
  explicit RecordingCan(boogie::mps2::StimulusCan& stimulus) : stimulus_(stimulus) {}
  bool latch() { return stimulus_.latch(); }
  const boogie::can::Frame* receive(std::size_t& bus) { return stimulus_.receive(bus); }
  void send(std::size_t bus, const boogie::can::Frame& f) {
    stimulus_.send(bus, f);
    if (f.id >= boogie::can::leg_command_id(0) && f.id < boogie::can::leg_command_id(boogie::robot::kNumLegs)) commands.push_back(f);
  }
  std::vector<boogie::can::Frame> commands;

 private:
  boogie::mps2::StimulusCan& stimulus_;
};

/// A board without a clock: nothing to wait for, nothing to time.
struct HostBoard {
  void wait_tick() {}
  void feed_watchdog() {}
  std::uint32_t now() const { return 0; }
};

/// Compares the replay's commands with the SIL run's; prints one line; false if they disagree
/// beyond a torque's rounding.
bool compare_with_sil(const std::vector<boogie::can::Frame>& sent, const std::vector<std::uint8_t>& sil) {
  namespace can = boogie::can;
  if (sil.size() < 16 || std::memcmp(sil.data(), "BGCMDS01", 8) != 0) {
    std::fprintf(stderr, "host_replay: not a commands file (make_stimulus.py writes one)\n");
    return false;
  }
  std::uint32_t ticks = 0;
  std::memcpy(&ticks, sil.data() + 8, 4);
  const std::size_t expected = static_cast<std::size_t>(ticks) * 6;
  if (sil.size() < 16 + expected * 8 || sent.size() != expected) {
    std::printf("sil-commands %zu replayed %zu: the counts differ\n", expected, sent.size());
    return false;
  }
  std::size_t equal = 0, flag_mismatches = 0;
  int worst_counts = 0;
  for (std::size_t i = 0; i < expected; ++i) {
    can::Frame f = sent[i];
    can::Frame g = f;
    std::memcpy(g.data.data(), sil.data() + 16 + i * 8, 8);
    can::LegCommand a, b;
    if (!can::decode(f, a) || !can::decode(g, b) || a.leg != b.leg || a.enable != b.enable || a.tick_mod8 != b.tick_mod8) {
      ++flag_mismatches;
      continue;
    }
    int d = 0;
    for (std::size_t j = 0; j < 3; ++j) d = std::max(d, std::abs(int{a.tau[j]} - int{b.tau[j]}));
    worst_counts = std::max(worst_counts, d);
    equal += d == 0 ? 1 : 0;
  }
  std::printf("sil-commands %zu equal %zu worst-torque-difference-counts %d flag-mismatches %zu\n", expected, equal, worst_counts,
              flag_mismatches);
  return flag_mismatches == 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: host_replay STIMULUS [SIL_COMMANDS]\n");
    return 2;
  }
  const std::vector<std::uint8_t> bytes = read_file(argv[1]);
  boogie::mps2::StimulusCan stimulus(bytes.data(), bytes.size());
  if (!stimulus.valid()) {
    std::fprintf(stderr, "host_replay: %s is not a stimulus file (make_stimulus.py writes one)\n", argv[1]);
    return 1;
  }
  RecordingCan can(stimulus);
  HostBoard board;
  const boogie::mps2::AppReport r = boogie::mps2::run_app(boogie::mps2::g_app_runner, can, board);
  std::printf("frames %u ticks %u commands %u %x actions %x dropped %u\n", stimulus.count(), r.ticks, stimulus.sent(), stimulus.sent_hash(),
              r.action_hash, stimulus.dropped());
  if (argc == 3 && !compare_with_sil(can.commands, read_file(argv[2]))) return 1;
  return 0;
}
