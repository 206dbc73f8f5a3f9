// `tick_count float|fixed N`: constructs a controller and runs N ticks. Under callgrind, the
// difference between two N gives the instructions of one tick without the set-up.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "boogie/core/controller.hpp"

namespace {

template <class T>
int run(long ticks) {
  boogie::core::Controller<T> controller(boogie::core::ControllerConfig{}, boogie::core::Gait::kTripod);
  boogie::core::JointSensors<T> sensors{};
  const boogie::core::CpgInput<T> input{};
  for (long n = 0; n < ticks; ++n) sensors.q_rad = controller.tick(sensors, input).q_ref_rad;
  return boogie::to_double(sensors.q_rad[0]) > 10.0 ? 1 : 0;  // keeps the loop observable
}

}  // namespace

int main(int argc, char** argv) {
  const long ticks = argc > 2 ? std::atol(argv[2]) : 0;
  if (argc != 3 || ticks <= 0 || (std::strcmp(argv[1], "float") != 0 && std::strcmp(argv[1], "fixed") != 0)) {
    std::fprintf(stderr, "usage: tick_count float|fixed TICKS (TICKS > 0)\n");
    return 2;
  }
  return std::strcmp(argv[1], "fixed") == 0 ? run<boogie::Q7_24>(ticks) : run<float>(ticks);
}
