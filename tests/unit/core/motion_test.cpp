// The host's command in the firmware (core/motion.hpp): the modes' state machine, every
// transition, the e-stop from every state, the rate limit, the host timeout, clamping and
// rejection; then through the runner, on the frames the firmware sends.
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "vector_can.hpp"

#include "boogie/common/can/protocol.hpp"
#include "boogie/core/firmware_runner.hpp"
#include "boogie/core/motion.hpp"

namespace boogie::core {
namespace {

constexpr double kRate = 1000.0;

MotionConfig waiting_for_a_host() {
  MotionConfig c;
  c.start_mode = RobotMode::kIdle;
  return c;
}

HostInbox mode(can::HostModeKind m, std::uint8_t gait = 0) {
  HostInbox in;
  in.mode_new = true;
  in.mode = {m, gait};
  return in;
}

HostInbox motion(double vx, double wz, double vy = 0.0) {
  HostInbox in;
  in.motion_new = true;
  in.motion = {static_cast<std::int16_t>(std::lround(vx / can::kSpeedLsb_mps)), static_cast<std::int16_t>(std::lround(vy / can::kSpeedLsb_mps)),
               static_cast<std::int16_t>(std::lround(wz / can::kRateLsb_rad_s))};
  return in;
}

/// Ticks `m` with no frames until `done(m)` or `limit` ticks; returns the ticks taken (limit if never).
template <class Done>
std::uint32_t run_until(ModeMachine<double>& m, std::uint32_t& tick, std::uint32_t limit, Done done) {
  for (std::uint32_t k = 0; k < limit; ++k) {
    if (done(m)) return k;
    m.tick({}, tick++);
  }
  return limit;
}

/// `n` ticks of a host commanding vx, wz (a motion frame every 10 ticks).
void command_for(ModeMachine<double>& m, std::uint32_t& tick, int n, double vx, double wz) {
  for (int k = 0; k < n; ++k) m.tick(k % 10 == 0 ? motion(vx, wz) : HostInbox{}, tick++);
}

/// A machine brought to `target` from IDLE by the host's requests (and the glides in between).
ModeMachine<double> in_mode(RobotMode target, std::uint32_t& tick) {
  ModeMachine<double> m(waiting_for_a_host(), kRate);
  const auto request = [&](can::HostModeKind k, RobotMode until) {
    m.tick(mode(k), tick++);
    EXPECT_LT(run_until(m, tick, 5000, [&](const ModeMachine<double>& x) { return x.mode() == until; }), 5000U);
  };
  switch (target) {
    case RobotMode::kIdle: break;
    case RobotMode::kStandingUp: m.tick(mode(can::HostModeKind::kStand), tick++); break;
    case RobotMode::kStand: request(can::HostModeKind::kStand, RobotMode::kStand); break;
    case RobotMode::kWalk: request(can::HostModeKind::kWalk, RobotMode::kWalk); break;
    case RobotMode::kSittingDown:
      request(can::HostModeKind::kStand, RobotMode::kStand);
      m.tick(mode(can::HostModeKind::kSit), tick++);
      break;
    case RobotMode::kSit: request(can::HostModeKind::kSit, RobotMode::kSit); break;
    case RobotMode::kSafe: m.tick(mode(can::HostModeKind::kSafe), tick++); break;
  }
  EXPECT_EQ(m.mode(), target) << robot_mode_name(target);
  return m;
}

constexpr RobotMode kAllModes[] = {RobotMode::kIdle, RobotMode::kStandingUp, RobotMode::kStand, RobotMode::kWalk,
                                   RobotMode::kSittingDown, RobotMode::kSit, RobotMode::kSafe};

TEST(ModeMachine, EveryTransitionOfTheTable) {
  struct Case {
    RobotMode from;
    can::HostModeKind request;
    RobotMode to;  ///< the mode right after the request's tick
  };
  using H = can::HostModeKind;
  using R = RobotMode;
  const Case cases[] = {
      {R::kIdle, H::kStand, R::kStandingUp},    {R::kIdle, H::kWalk, R::kStandingUp},     {R::kIdle, H::kSit, R::kStandingUp},
      {R::kIdle, H::kSafe, R::kSafe},           {R::kIdle, H::kIdle, R::kIdle},           {R::kStandingUp, H::kIdle, R::kIdle},
      {R::kStandingUp, H::kSafe, R::kSafe},     {R::kStandingUp, H::kWalk, R::kStandingUp}, {R::kStand, H::kWalk, R::kWalk},
      {R::kStand, H::kSit, R::kSittingDown},    {R::kStand, H::kIdle, R::kIdle},          {R::kStand, H::kSafe, R::kSafe},
      {R::kWalk, H::kStand, R::kStand},         {R::kWalk, H::kSit, R::kStand},           {R::kWalk, H::kIdle, R::kIdle},
      {R::kWalk, H::kSafe, R::kSafe},           {R::kSittingDown, H::kStand, R::kStandingUp}, {R::kSittingDown, H::kWalk, R::kStandingUp},
      {R::kSittingDown, H::kIdle, R::kIdle},    {R::kSit, H::kStand, R::kStandingUp},     {R::kSit, H::kWalk, R::kStandingUp},
      {R::kSit, H::kIdle, R::kIdle},            {R::kSit, H::kSafe, R::kSafe},            {R::kSafe, H::kWalk, R::kSafe},
      {R::kSafe, H::kStand, R::kSafe},          {R::kSafe, H::kIdle, R::kIdle},
  };
  for (const Case& c : cases) {
    std::uint32_t tick = 0;
    ModeMachine<double> m = in_mode(c.from, tick);
    m.tick(mode(c.request), tick++);
    EXPECT_EQ(m.mode(), c.to) << robot_mode_name(c.from) << " + " << static_cast<int>(c.request);
    EXPECT_EQ(m.servos_on(), c.to != R::kIdle && c.to != R::kSafe);
  }
}

TEST(ModeMachine, GlidesEndInTheirModesAfterTheirTimeAndWalkAsksForAStandFirst) {
  std::uint32_t tick = 0;
  ModeMachine<double> m(waiting_for_a_host(), kRate);
  m.tick(mode(can::HostModeKind::kWalk), tick++);
  EXPECT_EQ(m.mode(), RobotMode::kStandingUp);
  const std::uint32_t up = run_until(m, tick, 5000, [](const ModeMachine<double>& x) { return x.mode() != RobotMode::kStandingUp; });
  EXPECT_NEAR(up, MotionConfig{}.stand_up_s * kRate, 2.0);
  EXPECT_EQ(m.mode(), RobotMode::kStand);  // one tick in STAND, then WALK
  m.tick({}, tick++);
  EXPECT_EQ(m.mode(), RobotMode::kWalk);
  // SIT from WALK: the gait fades out in STAND first, then the glide down.
  command_for(m, tick, 500, 0.2, 0.0);
  EXPECT_EQ(m.activity(), 1.0);
  m.tick(mode(can::HostModeKind::kSit), tick++);
  EXPECT_EQ(m.mode(), RobotMode::kStand);
  const std::uint32_t faded = run_until(m, tick, 5000, [](const ModeMachine<double>& x) { return x.mode() == RobotMode::kSittingDown; });
  EXPECT_NEAR(faded, MotionConfig{}.gait_fade_s * kRate, 2.0);
  const std::uint32_t down = run_until(m, tick, 5000, [](const ModeMachine<double>& x) { return x.mode() == RobotMode::kSit; });
  EXPECT_NEAR(down, MotionConfig{}.sit_down_s * kRate, 2.0);
}

TEST(ModeMachine, TheCommandIsRateLimitedEveryTickAndZeroOutsideWalk) {
  std::uint32_t tick = 0;
  ModeMachine<double> m = in_mode(RobotMode::kStand, tick);
  m.tick(motion(0.35, 0.6), tick++);
  EXPECT_EQ(m.command().vx_mps, 0.0);  // STAND: the host's command waits
  m.tick(mode(can::HostModeKind::kWalk), tick++);
  const MotionConfig c;
  const double dv = c.accel_mps2 / kRate;
  const double dw = c.yaw_accel_rad_s2 / kRate;
  double vx = m.command().vx_mps;
  double wz = m.command().wz_rad_s;
  for (int k = 0; k < 2000; ++k) {
    // A step from full ahead to full astern, a frame every 10 ticks.
    m.tick(k % 10 != 0 ? HostInbox{} : k < 1000 ? motion(0.35, 0.6) : motion(-0.15, -0.6), tick++);
    ASSERT_LE(std::abs(m.command().vx_mps - vx), dv + 1e-12) << k;
    ASSERT_LE(std::abs(m.command().wz_rad_s - wz), dw + 1e-12) << k;
    vx = m.command().vx_mps;
    wz = m.command().wz_rad_s;
    if (k == 999) {
      EXPECT_DOUBLE_EQ(vx, 0.35);
      EXPECT_DOUBLE_EQ(wz, 0.6);
    }
  }
  EXPECT_DOUBLE_EQ(vx, -0.15);
  EXPECT_DOUBLE_EQ(wz, -0.6);
}

TEST(ModeMachine, AHostSilentForTheTimeoutStopsTheGaitButNotTheServosAndItsReturnWalksAgain) {
  std::uint32_t tick = 0;
  ModeMachine<double> m = in_mode(RobotMode::kWalk, tick);
  std::uint32_t last_frame = 0;
  for (int k = 0; k < 1000; ++k) {
    if (k % 10 == 0) last_frame = tick;
    m.tick(k % 10 == 0 ? motion(0.2, 0.0) : HostInbox{}, tick++);
  }
  EXPECT_EQ(m.activity(), 1.0);
  run_until(m, tick, 1000, [](const ModeMachine<double>& x) { return x.host_silent(); });
  EXPECT_EQ(tick - 1 - last_frame, static_cast<std::uint32_t>(MotionConfig{}.host_timeout_s * kRate));  // the tick it fired on
  run_until(m, tick, 1000, [](const ModeMachine<double>& x) { return x.activity() == 0.0; });
  EXPECT_EQ(m.mode(), RobotMode::kWalk);  // not SAFE: powered, standing
  EXPECT_TRUE(m.servos_on());
  EXPECT_EQ(m.counters().timeouts, 1U);
  m.tick(motion(0.2, 0.0), tick++);
  EXPECT_FALSE(m.host_silent());
  command_for(m, tick, 500, 0.2, 0.0);
  EXPECT_EQ(m.activity(), 1.0);
}

TEST(ModeMachine, OutOfRangeValuesAreClampedAndCountedAndUnknownModesRejected) {
  std::uint32_t tick = 0;
  ModeMachine<double> m = in_mode(RobotMode::kWalk, tick);
  const MotionConfig c;
  m.tick(motion(0.9, -2.0), tick++);
  EXPECT_DOUBLE_EQ(m.target().vx_mps, c.vx_max_mps);
  EXPECT_DOUBLE_EQ(m.target().wz_rad_s, -c.wz_max_rad_s);
  m.tick(motion(0.1, 0.0, 0.05), tick++);  // this gait cannot strafe
  EXPECT_EQ(m.target().vy_mps, 0.0);
  m.tick(motion(0.1, 0.2), tick++);
  EXPECT_EQ(m.counters().clamped, 2U);
  EXPECT_EQ(m.counters().motions, 3U);
  m.tick(mode(static_cast<can::HostModeKind>(9)), tick++);
  m.tick(mode(can::HostModeKind::kIdle, 7), tick++);  // no gait 7
  EXPECT_EQ(m.counters().rejected, 2U);
  EXPECT_EQ(m.mode(), RobotMode::kWalk);  // neither was obeyed
}

TEST(ModeMachine, WalksAtTheStartCommandUntilAHostSpeaks) {
  MotionConfig c;
  c.start_vx_mps = 0.1;
  ModeMachine<double> m(c, kRate);
  EXPECT_EQ(m.mode(), RobotMode::kWalk);
  EXPECT_EQ(m.command().vx_mps, 0.1);
  EXPECT_EQ(m.activity(), 1.0);
  for (std::uint32_t t = 0; t < 5000; ++t) m.tick({}, t);
  EXPECT_FALSE(m.host_silent());  // no host yet: no timeout
  EXPECT_EQ(m.activity(), 1.0);
}

TEST(StrideMap, StridesForwardTurnsDifferentiallyAndFadesWithTheActivity) {
  const MotionConfig c;
  const StrideMap<double> map = StrideMap<double>::from(c);
  const GaitShape<double> ahead = map.shape({c.speed_per_stride_mps, 0.0, 0.0}, 1.0);
  for (double s : ahead.stride) EXPECT_NEAR(s, 1.0, 1e-3);  // the table's own speed at stride 1
  // The table's points, inverted; in between, monotonic.
  for (const auto& [stride, speed] : kSpeedOfStride) EXPECT_NEAR(map.stride_for(speed), stride, 1e-12);
  double before = -1.0;
  for (double u = 0.0; u < 1.8; u += 0.01) {
    EXPECT_GT(map.stride_for(u), before);
    before = map.stride_for(u);
  }
  const GaitShape<double> left = map.shape({0.0, 0.0, 0.5 * c.yaw_rate_per_stride_rad_s}, 1.0);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) EXPECT_NEAR(left.stride[leg], robot::is_left(leg) ? -0.5 : 0.5, 1e-12);
  const GaitShape<double> back = map.shape({-c.speed_per_stride_mps, 0.0, 0.0}, 0.5);
  for (double s : back.stride) EXPECT_NEAR(s, -0.5, 1e-3);
  EXPECT_EQ(back.lift, 0.5);
  const GaitShape<double> beyond = map.shape({10.0, 0.0, 0.0}, 1.0);
  for (double s : beyond.stride) EXPECT_EQ(s, c.stride_max);
}

// ---- through the runner, on the frames ----------------------------------------------------------

using test::VectorCan;

CpgInput<double> tripod_input() {
  CpgInput<double> in{1.0, {}};
  for (double& t : in.theta_hk_rad) t = aligned_theta_hk_rad(gait_pattern(Gait::kTripod).duty_factor);
  return in;
}

/// A firmware and its plant and host: feedback every tick, the host's frames when given.
struct Bench {
  explicit Bench(const ControllerConfig& config = [] {
    ControllerConfig c;
    c.motion.start_mode = RobotMode::kIdle;
    return c;
  }())
      : runner(FirmwareNodeConfig{}, BusWiring{}, config, Gait::kTripod, tripod_input()) {}
  FirmwareRunner<double> runner;
  std::array<can::E2eSender, robot::kNumJoints> tx{};
  can::E2eSender mode_tx, motion_tx, estop_tx;
  VectorCan can;
  std::uint32_t tick = 0;

  /// One tick with `host` frames; whether every leg's command enabled its servos.
  bool step(const std::vector<can::Frame>& host = {}) {
    can.inbox.clear();
    can.next = 0;
    can.sent.clear();
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      can.inbox.emplace_back(can::encode(can::ServoFeedback{static_cast<std::uint8_t>(j), can::kServoEnabled, 0, 0, 0}, tx[j]),
                             can::default_bus_of_leg(j / 3));
    }
    for (const can::Frame& f : host) can.inbox.emplace_back(f, 0);
    runner.step(can);
    ++tick;
    bool all = true;
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      can::LegCommand c;
      EXPECT_TRUE(can::decode(can.sent[leg].first, c));
      all = all && c.enable;
      if (!c.enable) {
        EXPECT_EQ(c.tau, (std::array<std::int16_t, 3>{}));
      }
    }
    return all;
  }
  can::Frame mode_frame(can::HostModeKind m) { return can::encode(can::HostMode{m, 0}, mode_tx); }
  can::Frame motion_frame(double vx, double wz) {
    return can::encode(can::HostMotion{static_cast<std::int16_t>(std::lround(vx * 1000)), 0, static_cast<std::int16_t>(std::lround(wz * 1000))},
                       motion_tx);
  }
};

TEST(HostOverTheBus, IdleCommandsLimpServosAndAWalkRequestStandsUpThenWalks) {
  Bench b;
  EXPECT_FALSE(b.step());  // IDLE: limp
  EXPECT_FALSE(b.step({b.mode_frame(can::HostModeKind::kWalk), b.motion_frame(0.2, 0.0)}));  // taken at the next host work tick
  bool powered = false;
  for (int n = 0; n < 4 && !powered; ++n) powered = b.step();
  EXPECT_TRUE(powered);
  EXPECT_EQ(b.runner.law().modes().mode(), RobotMode::kStandingUp);
  for (int k = 0; k < 1100; ++k) b.step(k % 10 == 0 ? std::vector<can::Frame>{b.motion_frame(0.2, 0.0)} : std::vector<can::Frame>{});
  EXPECT_EQ(b.runner.law().modes().mode(), RobotMode::kWalk);
  EXPECT_EQ(b.runner.node().counters().rejected, 0U);
}

TEST(HostOverTheBus, ACorruptedHostFrameIsRejectedAndCounted) {
  Bench b;
  can::Frame f = b.mode_frame(can::HostModeKind::kWalk);
  f.data[2] ^= 0x01;  // the gait byte, under the CRC
  EXPECT_FALSE(b.step({f}));
  EXPECT_FALSE(b.step());
  EXPECT_EQ(b.runner.law().modes().mode(), RobotMode::kIdle);
  EXPECT_EQ(b.runner.node().counters().rejected, 1U);
  can::Frame short_frame = b.motion_frame(0.1, 0.0);
  short_frame.len = 6;  // not the message's length
  b.step({short_frame});
  b.step();
  EXPECT_EQ(b.runner.law().modes().counters().motions, 0U);
}

TEST(HostOverTheBus, AnEStopIsObeyedFromEveryStateWithinOneTick) {
  for (RobotMode from : kAllModes) {
    Bench b;
    // Bring it to `from` over the bus. Host frames are taken at the next host work tick (within 4).
    const auto settle = [&] {
      for (int n = 0; n < 4 && b.runner.law().modes().mode() != from; ++n) b.step();
    };
    const auto drive = [&](can::HostModeKind k, RobotMode until) {
      b.step({b.mode_frame(k)});
      for (int n = 0; n < 3000 && b.runner.law().modes().mode() != until; ++n) b.step();
    };
    switch (from) {
      case RobotMode::kIdle: break;
      case RobotMode::kStandingUp:
        b.step({b.mode_frame(can::HostModeKind::kStand)});
        settle();
        break;
      case RobotMode::kStand: drive(can::HostModeKind::kStand, RobotMode::kStand); break;
      case RobotMode::kWalk: drive(can::HostModeKind::kWalk, RobotMode::kWalk); break;
      case RobotMode::kSittingDown:
        drive(can::HostModeKind::kStand, RobotMode::kStand);
        b.step({b.mode_frame(can::HostModeKind::kSit)});
        settle();
        break;
      case RobotMode::kSit: drive(can::HostModeKind::kSit, RobotMode::kSit); break;
      case RobotMode::kSafe:
        b.step({b.mode_frame(can::HostModeKind::kSafe)});
        settle();
        break;
    }
    ASSERT_EQ(b.runner.law().modes().mode(), from);
    EXPECT_FALSE(b.step({can::encode(can::EStop{can::Node::kHost, 0}, b.estop_tx)})) << robot_mode_name(from);
    EXPECT_EQ(b.runner.node().state(), FirmwareState::kEStopped);
    // Nothing the host says afterwards powers the servos again.
    EXPECT_FALSE(b.step({b.mode_frame(can::HostModeKind::kIdle)}));
    for (int n = 0; n < 1500; ++n) ASSERT_FALSE(b.step(n == 0 ? std::vector<can::Frame>{b.mode_frame(can::HostModeKind::kWalk)} : std::vector<can::Frame>{}));
  }
}

TEST(HostOverTheBus, TheHeartbeatCarriesTheRobotsMode) {
  Bench b;
  b.step();  // tick 0: a heartbeat tick
  can::Heartbeat h;
  ASSERT_TRUE(can::decode(b.can.sent[robot::kNumLegs].first, h));
  EXPECT_EQ(h.flags, static_cast<std::uint8_t>(RobotMode::kIdle));
  b.step({b.mode_frame(can::HostModeKind::kSafe)});
  while (b.tick % 100 != 0) b.step();
  b.step();
  ASSERT_TRUE(can::decode(b.can.sent[robot::kNumLegs].first, h));
  EXPECT_EQ(h.flags, static_cast<std::uint8_t>(RobotMode::kSafe));
}

}  // namespace
}  // namespace boogie::core
