// Runs both number types of the controller so that every core function is referenced by the
// image; see CMakeLists.txt. This image is linked, not run (the QEMU port is its own issue).
#include "boogie/core/controller.hpp"

namespace {

template <class T>
int run_controller(boogie::core::Gait gait) {
  using boogie::lit;
  boogie::core::Controller<T> controller(boogie::core::ControllerConfig{}, gait);
  boogie::core::JointSensors<T> sensors{};
  boogie::core::CpgInput<T> input{};
  controller.set_gait(boogie::core::Gait::kRipple);
  int checksum = 0;
  for (int i = 0; i < 100; ++i) {
    const auto& out = controller.tick(sensors, input);
    checksum += out.tau_Nm[0] < lit<T>(0.0) ? 1 : 0;
  }
  return checksum + (boogie::core::validate(boogie::core::ControllerConfig{}) == boogie::core::ConfigError::kOk ? 0 : 1);
}

int run_all() {
  return run_controller<float>(boogie::core::Gait::kTripod) + run_controller<boogie::Q7_24>(boogie::core::Gait::kWave);
}

}  // namespace

extern "C" [[noreturn]] void _start() {
  volatile int result = run_all();
  (void)result;
  for (;;) {
  }
}
