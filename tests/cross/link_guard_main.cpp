// Runs both number types of the controller so that every core function is referenced by the
// image; see CMakeLists.txt. This image is linked, not run (the firmware image, firmware/port/mps2,
// runs in QEMU).
#include "boogie/common/can/protocol.hpp"
#include "boogie/common/can/quantize.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/core/firmware_runner.hpp"
#include "boogie/core/policy_blob.hpp"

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

/// The CAN codec as the firmware will use it: a command out, feedback in, E2E both ways.
int run_protocol(float tau_Nm) {
  namespace can = boogie::can;
  can::E2eSender tx;
  can::LegCommand command{0, true, {can::torque_command(tau_Nm), 0, 0}};
  can::Frame f = can::encode(command, tx);
  can::E2eReceiver rx;
  const bool ok = rx.check(f, can::protection_id(f.id), 1) != can::E2eStatus::kCrcError;
  can::ServoFeedback feedback{};
  f = can::encode(can::ServoFeedback{3, can::kServoEnabled, can::quantize<std::int16_t>(tau_Nm, 1e-4f), 0, 0}, tx);
  return (ok ? 0 : 1) + (can::decode(f, feedback) ? feedback.angle : 0);
}

/// The firmware's runner around the float controller: feedback in, supervisor, commands out.
struct FeedbackCan {
  boogie::can::Frame frames[18];
  std::size_t next = 0;
  std::uint8_t first_command_byte = 0;
  std::size_t sent = 0;
  const boogie::can::Frame* receive(std::size_t& bus) {
    if (next == 18) return nullptr;
    bus = 0;
    return &frames[next++];
  }
  void send(std::size_t, const boogie::can::Frame& f) {
    if (sent++ == 0) first_command_byte = f.data[2];
  }
};
boogie::core::FirmwareRunner<float> g_runner(boogie::core::FirmwareNodeConfig{}, boogie::core::BusWiring{}, boogie::core::ControllerConfig{},
                                             boogie::core::Gait::kTripod, boogie::core::CpgInput<float>{});
FeedbackCan g_can;

int run_node(float angle_rad) {
  namespace can = boogie::can;
  can::E2eSender tx;
  for (std::uint8_t j = 0; j < 18; ++j) {
    g_can.frames[j] = can::encode(can::ServoFeedback{j, can::kServoEnabled, can::quantize<std::int16_t>(angle_rad, 1e-4f), 0, 0}, tx);
  }
  g_runner.step(g_can);
  return g_can.first_command_byte + (g_runner.node().feedback_complete() ? 1 : 0);
}

/// The exported policy's blob read in place, as a firmware loading one from flash would.
int run_blob(std::uint8_t first) {
  alignas(4) static std::uint8_t blob[64] = {};
  blob[0] = first;
  boogie::core::PolicyBlob b;
  return static_cast<int>(boogie::core::parse_policy_blob(blob, sizeof blob, b).status);
}

int run_all() {
  volatile float tau_Nm = 1.5f;  // not a constant: the codec's arithmetic stays in the image
  return run_controller<float>(boogie::core::Gait::kTripod) + run_controller<boogie::Q7_24>(boogie::core::Gait::kWave) +
         run_protocol(tau_Nm) + run_node(tau_Nm) + run_blob(static_cast<std::uint8_t>(tau_Nm));
}

}  // namespace

extern "C" [[noreturn]] void _start() {
  volatile int result = run_all();
  (void)result;
  for (;;) {
  }
}
