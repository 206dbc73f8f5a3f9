// The MCU side of the host/MCU comparison (QEMU mps2-an386 or -an500): runs the sequence and
// prints its hashes and the instructions a tick took (QEMU -icount shift=0), then what each part
// of the tick costs alone, and exits 0.
#include "boogie/mps2/semihosting.hpp"
#include "boogie/mps2/stack.hpp"
#include "boogie/mps2/timer.hpp"
#include "tick_sequence.hpp"

namespace {

namespace mps2 = boogie::mps2;

/// Instructions per call of `f` over `n` calls.
template <class F>
std::uint32_t instructions_per_call(std::uint32_t n, F&& f) {
  mps2::start_timer();
  for (std::uint32_t k = 0; k < n; ++k) f(k);
  return mps2::timer_counts() * mps2::kInstructionsPerTimerCount / n;
}

// Static storage, as in a firmware: the stack holds frames only.
boogie::mcu_test::Firmware g_firmware;
boogie::core::Controller<float> g_controller(boogie::core::ControllerConfig{}, boogie::core::Gait::kTripod);
boogie::core::Controller<boogie::Q7_24> g_fixed(boogie::core::ControllerConfig{}, boogie::core::Gait::kTripod);
boogie::core::FirmwareNode<float> g_node;
boogie::core::PolicyNet<std::int16_t> g_net(boogie::policy_data::kNet);
boogie::core::Cpg<float> g_cpg(boogie::core::CpgConfig{}, 1e-3, boogie::core::Gait::kTripod);

}  // namespace

int main() {
  using namespace boogie;
  constexpr std::uint32_t kTicks = 10000;  // 10 s at 1 kHz
  std::uint32_t counts = 0;
  const auto result = mcu_test::run(g_firmware, kTicks, [&](bool begin) {
    if (begin) mps2::start_timer();
    else counts = mps2::timer_counts();
  });
  mps2::print("float ", result.float_hash, true);
  mps2::print(" fixed ", result.fixed_hash, true);
  // The node and both controllers tick inside the timed loop: the count is for all three.
  mps2::print(" instructions-per-tick ", counts * mps2::kInstructionsPerTimerCount / kTicks);
  // The deepest the stack went over the 10,000 ticks (the objects are static).
  mps2::print(" stack-bytes ", mps2::stack_used_bytes());
  mps2::write("\n");

  // The parts alone, 1000 calls each.
  core::Controller<float>& controller = g_controller;
  constexpr core::CpgInput<float> input = mcu_test::tripod_input<float>();
  core::JointSensors<float> sensors{};
  mps2::print("float-controller ", instructions_per_call(1000, [&](std::uint32_t) { controller.tick(sensors, input); }));
  core::Controller<Q7_24>& fixed = g_fixed;
  constexpr core::CpgInput<Q7_24> qinput = mcu_test::tripod_input<Q7_24>();
  core::JointSensors<Q7_24> qsensors{};
  mps2::print(" fixed-controller ", instructions_per_call(1000, [&](std::uint32_t) { fixed.tick(qsensors, qinput); }));
  core::FirmwareNode<float>& node = g_node;
  std::array<can::E2eSender, robot::kNumJoints> tx{};
  std::array<float, robot::kNumJoints> tau{};
  mps2::print(" node-18-frames-in-6-out ", instructions_per_call(1000, [&](std::uint32_t k) {
          for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
            node.on_frame(can::encode(can::ServoFeedback{static_cast<std::uint8_t>(j), can::kServoEnabled, 100, 0, 0}, tx[j]), 0, k);
          }
          node.supervise(k);
          node.commands(tau);
        }));
  mps2::write("\n");
  // The policy alone: a whole inference, and per multiply-accumulate.
  core::PolicyNet<std::int16_t>& net = g_net;
  float obs[core::kMaxObservation] = {};
  for (std::size_t i = 0; i < core::kMaxObservation; ++i) obs[i] = 0.01f * static_cast<float>(i % 50) - 0.2f;
  const std::uint32_t per_inference = instructions_per_call(100, [&](std::uint32_t) { net.infer(obs); });
  mps2::print("policy-inference ", per_inference);
  mps2::print(" begin ", instructions_per_call(100, [&](std::uint32_t) { net.begin(obs); }));
  mps2::print(" macs ", static_cast<std::uint32_t>(policy_data::kNet.macs()));
  mps2::print(" instructions-per-mac-x1000 ", static_cast<std::uint32_t>(1000ULL * per_inference / policy_data::kNet.macs()));
  mps2::write("\n");
  volatile float sink = 0;
  float a = 0.1f;
  mps2::print("sin_cos ", instructions_per_call(1000, [&](std::uint32_t) { auto r = math::sin_cos(a); sink = r.sin; a += 0.001f; }));
  mps2::print(" atan2 ", instructions_per_call(1000, [&](std::uint32_t) { sink = math::atan2(a, 0.3f); a += 0.001f; }));
  mps2::print(" sigmoid ", instructions_per_call(1000, [&](std::uint32_t) { sink = math::sigmoid(a); a += 0.001f; }));
  mps2::print(" sqrt ", instructions_per_call(1000, [&](std::uint32_t) { sink = sqrt(a); a += 0.001f; }));
  mps2::print(" div ", instructions_per_call(1000, [&](std::uint32_t) { sink = 1.0f / a; a += 0.001f; }));
  mps2::print(" wrap_unit ", instructions_per_call(1000, [&](std::uint32_t) { sink = math::wrap_unit(a); a += 0.001f; }));
  core::Cpg<float>& cpg = g_cpg;
  mps2::print(" cpg ", instructions_per_call(1000, [&](std::uint32_t) { cpg.step(input); }));
  std::array<can::Frame, 1> fr{};
  can::E2eSender txs{};
  mps2::print(" encode ", instructions_per_call(1000, [&](std::uint32_t k) { fr[0] = can::encode(can::ServoFeedback{1, can::kServoEnabled, static_cast<std::int16_t>(k), 0, 0}, txs); }));
  mps2::print(" on_frame ", instructions_per_call(1000, [&](std::uint32_t k) { node.on_frame(fr[0], 0, k); }));
  mps2::print(" supervise ", instructions_per_call(1000, [&](std::uint32_t k) { node.supervise(k); }));
  mps2::print(" commands ", instructions_per_call(1000, [&](std::uint32_t) { node.commands(tau); }));
  mps2::write("\n");
  return 0;
}
