// The host side of the recorded-run replay: the stimulus file through the same firmware code.
// Usage: host_replay STIMULUS
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

#include "boogie/mps2/stimulus_can.hpp"
#include "replay.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: host_replay STIMULUS\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  boogie::mps2::StimulusCan can(bytes.data(), bytes.size());
  if (!can.valid()) {
    std::fprintf(stderr, "host_replay: %s is not a stimulus file (make_stimulus.py writes one)\n", argv[1]);
    return 1;
  }
  static boogie::mcu_test::Firmware fw;
  const auto r = boogie::mcu_test::replay(fw, can, [] { return std::uint32_t{0}; });
  std::printf("frames %u ticks %u commands %u %x actions %x dropped %u\n", can.count(), r.ticks, can.sent(), can.sent_hash(), r.action_hash,
              r.dropped_frames);
  return 0;
}
