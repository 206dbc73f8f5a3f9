// The CAN protocol's codec and its end-to-end protection.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "boogie/common/can/e2e.hpp"
#include "boogie/common/can/protocol.hpp"
#include "boogie/common/can/quantize.hpp"

namespace boogie::can {
namespace {

TEST(Crc8, IsSaeJ1850) {
  const std::array<std::uint8_t, 9> check{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(Crc8J1850::of(check, check.size()), 0x4B);  // the catalogued check value
  // Examples of AUTOSAR's CRC library specification for CRC8 SAE-J1850.
  EXPECT_EQ(Crc8J1850::of(std::array<std::uint8_t, 4>{0x00, 0x00, 0x00, 0x00}, 4), 0x59);
  EXPECT_EQ(Crc8J1850::of(std::array<std::uint8_t, 3>{0xF2, 0x01, 0x83}, 3), 0x37);
  EXPECT_EQ(Crc8J1850::of(std::array<std::uint8_t, 4>{0x0F, 0xAA, 0x00, 0x55}, 4), 0x79);
}

TEST(Protocol, IdsAreUniqueInOrderAndFollowUrgency) {
  std::set<std::uint16_t> ids;
  std::uint16_t previous = 0;
  const auto rank = [](Kind k) {
    switch (k) {
      case Kind::kEStop: return 0;
      case Kind::kSync: return 1;
      case Kind::kLegCommand:
      case Kind::kHostMode:
      case Kind::kHostMotion: return 2;
      case Kind::kServoFeedback:
      case Kind::kFoot:
      case Kind::kImuAttitude:
      case Kind::kImuRate:
      case Kind::kImuAccel: return 3;
      case Kind::kHeartbeat: return 4;
    }
    return 5;
  };
  int previous_rank = -1;
  for (const MessageSpec& m : kMessages) {
    EXPECT_TRUE(ids.insert(m.id).second) << m.id;
    EXPECT_GE(m.id, previous);
    EXPECT_LE(m.id, kMaxStandardId);
    EXPECT_LE(m.len, kClassicMaxData) << m.id;  // every frame fits classic CAN
    EXPECT_GE(m.len, kE2eBytes);
    EXPECT_GE(rank(m.kind), previous_rank) << "id " << m.id << " is more urgent than its place";
    previous_rank = rank(m.kind);
    previous = m.id;
  }
  EXPECT_EQ(ids.size(), kMessageCount);
  EXPECT_EQ(find_message(0x7FF), nullptr);
}

/// Every message of the table with random contents, encoded.
std::vector<Frame> random_frames(std::mt19937& rng) {
  std::uniform_int_distribution<int> i16(-32768, 32767);
  std::uniform_int_distribution<int> u8(0, 255);
  E2eSender e2e;
  std::vector<Frame> frames;
  for (const MessageSpec& m : kMessages) {
    switch (m.kind) {
      case Kind::kEStop: frames.push_back(encode(EStop{Node::kHost, static_cast<std::uint8_t>(u8(rng))}, e2e)); break;
      case Kind::kSync: frames.push_back(encode(Sync{static_cast<std::uint32_t>(rng())}, e2e)); break;
      case Kind::kLegCommand: {
        LegCommand c{static_cast<std::uint8_t>(m.id - kIdLegCommand), (rng() & 1U) != 0, {}};
        for (auto& t : c.tau) t = static_cast<std::int16_t>(i16(rng));
        frames.push_back(encode(c, e2e));
        break;
      }
      case Kind::kHostMode:
        frames.push_back(encode(HostMode{HostModeKind::kWalk, 2}, e2e));
        break;
      case Kind::kHostMotion:
        frames.push_back(encode(HostMotion{static_cast<std::int16_t>(i16(rng)), static_cast<std::int16_t>(i16(rng)), static_cast<std::int16_t>(i16(rng))}, e2e));
        break;
      case Kind::kServoFeedback:
        frames.push_back(encode(ServoFeedback{static_cast<std::uint8_t>(m.id - kIdServoFeedback), static_cast<std::uint8_t>(rng() & 0xFU),
                                              static_cast<std::int16_t>(i16(rng)), static_cast<std::int16_t>(i16(rng)),
                                              static_cast<std::int16_t>(i16(rng))},
                                e2e));
        break;
      case Kind::kFoot:
        frames.push_back(encode(Foot{static_cast<std::uint8_t>(m.id - kIdFoot), (rng() & 1U) != 0, static_cast<std::uint16_t>(rng())}, e2e));
        break;
      case Kind::kImuAttitude:
      case Kind::kImuRate:
      case Kind::kImuAccel: {
        ImuTriple t;
        for (auto& v : t.v) v = static_cast<std::int16_t>(i16(rng));
        frames.push_back(encode(m.id, t, e2e));
        break;
      }
      case Kind::kHeartbeat:
        frames.push_back(encode(Heartbeat{m.sender, NodeState::kOperational, static_cast<std::uint8_t>(u8(rng))}, e2e));
        break;
    }
  }
  return frames;
}

TEST(Protocol, EveryMessageRoundTrips) {
  std::mt19937 rng(7);
  for (int round = 0; round < 200; ++round) {
    E2eSender e2e;
    LegCommand c{static_cast<std::uint8_t>(round % 6), (round & 1) != 0, {}, static_cast<std::uint8_t>(round % 8)};
    for (auto& t : c.tau) t = static_cast<std::int16_t>(static_cast<int>(rng() % 65536) - 32768);
    LegCommand c2;
    ASSERT_TRUE(decode(encode(c, e2e), c2));
    EXPECT_EQ(c2.leg, c.leg);
    EXPECT_EQ(c2.enable, c.enable);
    EXPECT_EQ(c2.tick_mod8, c.tick_mod8);
    EXPECT_EQ(c2.tau, c.tau);

    const ServoFeedback fb{static_cast<std::uint8_t>(round % 18), static_cast<std::uint8_t>(round % 16), static_cast<std::int16_t>(rng()),
                           static_cast<std::int16_t>(rng()), static_cast<std::int16_t>(rng())};
    ServoFeedback fb2;
    ASSERT_TRUE(decode(encode(fb, e2e), fb2));
    EXPECT_EQ(fb2.joint, fb.joint);
    EXPECT_EQ(fb2.status, fb.status);
    EXPECT_EQ(fb2.angle, fb.angle);
    EXPECT_EQ(fb2.velocity, fb.velocity);
    EXPECT_EQ(fb2.torque, fb.torque);

    const Foot foot{static_cast<std::uint8_t>(round % 6), (round & 2) != 0, static_cast<std::uint16_t>(rng())};
    Foot foot2;
    ASSERT_TRUE(decode(encode(foot, e2e), foot2));
    EXPECT_EQ(foot2.leg, foot.leg);
    EXPECT_EQ(foot2.contact, foot.contact);
    EXPECT_EQ(foot2.force, foot.force);

    const Sync sync{static_cast<std::uint32_t>(rng())};
    Sync sync2;
    ASSERT_TRUE(decode(encode(sync, e2e), sync2));
    EXPECT_EQ(sync2.tick, sync.tick);

    const HostMode mode{static_cast<HostModeKind>(round % 16), static_cast<std::uint8_t>(rng())};
    HostMode mode2;
    ASSERT_TRUE(decode(encode(mode, e2e), mode2));
    EXPECT_EQ(mode2.mode, mode.mode);  // a value past the modes arrives as sent: the firmware judges it
    EXPECT_EQ(mode2.gait, mode.gait);

    const HostMotion motion{static_cast<std::int16_t>(rng()), static_cast<std::int16_t>(rng()), static_cast<std::int16_t>(rng())};
    HostMotion motion2;
    ASSERT_TRUE(decode(encode(motion, e2e), motion2));
    EXPECT_EQ(motion2.vx, motion.vx);
    EXPECT_EQ(motion2.vy, motion.vy);
    EXPECT_EQ(motion2.wz, motion.wz);

    ImuTriple imu;
    for (auto& v : imu.v) v = static_cast<std::int16_t>(rng());
    for (std::uint16_t id : {kIdImuAttitude, kIdImuRate, kIdImuAccel}) {
      ImuTriple imu2;
      ASSERT_TRUE(decode(encode(id, imu, e2e), imu2));
      EXPECT_EQ(imu2.v, imu.v);
    }

    const EStop stop{Node::kFirmware, static_cast<std::uint8_t>(round)};
    EStop stop2;
    ASSERT_TRUE(decode(encode(stop, e2e), stop2));
    EXPECT_EQ(stop2.source, stop.source);
    EXPECT_EQ(stop2.reason, stop.reason);

    const Heartbeat hb{servo_node(static_cast<std::size_t>(round % 6)), static_cast<NodeState>(round % 4), static_cast<std::uint8_t>(round)};
    Heartbeat hb2;
    ASSERT_TRUE(decode(encode(hb, e2e), hb2));
    EXPECT_EQ(hb2.node, hb.node);
    EXPECT_EQ(hb2.state, hb.state);
    EXPECT_EQ(hb2.flags, hb.flags);
  }
}

TEST(Protocol, DecodersRefuseOtherFrames) {
  E2eSender e2e;
  Frame f = encode(LegCommand{2, true, {1, 2, 3}}, e2e);
  ServoFeedback fb;
  EXPECT_FALSE(decode(f, fb));  // another message
  LegCommand c;
  f.len = 7;
  EXPECT_FALSE(decode(f, c));  // wrong length
  f.len = 8;
  f.id = leg_command_id(6);  // past the last leg
  EXPECT_FALSE(decode(f, c));
}

TEST(E2e, EverySingleBitCorruptionIsDetected) {
  std::mt19937 rng(11);
  long flips = 0;
  for (int set = 0; set < 20; ++set) {
    for (const Frame& good : random_frames(rng)) {
      const std::uint16_t pid = protection_id(good.id);
      {
        E2eReceiver rx;
        ASSERT_EQ(rx.check(good, pid, 0), E2eStatus::kFirst) << good.id;
      }
      for (std::size_t bit = 0; bit < 8U * good.len; ++bit) {
        Frame bad = good;
        bad.data[bit / 8] = static_cast<std::uint8_t>(bad.data[bit / 8] ^ (1U << (bit % 8)));
        E2eReceiver rx;
        EXPECT_EQ(rx.check(bad, pid, 0), E2eStatus::kCrcError) << "id " << good.id << " bit " << bit;
        EXPECT_EQ(rx.counters().crc_errors, 1U);
        ++flips;
      }
      // The same payload under another id (or protocol version) fails too.
      E2eReceiver rx;
      EXPECT_EQ(rx.check(good, data_id(good.id, kProtocolVersion + 1), 0), E2eStatus::kCrcError);
    }
  }
  std::printf("[figure] E2E: %ld single-bit corruptions of %zu messages x 20 random payloads, all detected\n", flips, kMessageCount);
}

// What the fault campaign's corruption relies on (issue 8): CRC-8 SAE J1850 over these frames has
// Hamming distance 3 — every 2-bit corruption is caught — and not 4: some 3-bit ones pass.
TEST(E2e, EveryTwoBitCorruptionIsDetectedSomeThreeBitOnesAreNot) {
  std::mt19937 rng(12);
  long pairs = 0, triples = 0, passed = 0;
  for (const Frame& good : random_frames(rng)) {
    const std::uint16_t pid = protection_id(good.id);
    const std::size_t bits = 8U * good.len;
    const auto flip = [](Frame& f, std::size_t bit) { f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1U << (bit % 8))); };
    for (std::size_t a = 0; a < bits; ++a) {
      for (std::size_t b = a + 1; b < bits; ++b) {
        Frame bad = good;
        flip(bad, a);
        flip(bad, b);
        EXPECT_NE(bad.data[0], e2e_crc(bad, pid)) << "id " << good.id << " bits " << a << ", " << b;
        ++pairs;
        if (good.len != kClassicMaxData) continue;
        for (std::size_t c = b + 1; c < bits; ++c) {  // 8-byte frames only: 41,664 patterns each
          Frame worse = bad;
          flip(worse, c);
          ++triples;
          if (worse.data[0] == e2e_crc(worse, pid)) ++passed;
        }
      }
    }
  }
  EXPECT_GT(passed, 0);
  EXPECT_LT(static_cast<double>(passed) / static_cast<double>(triples), 0.01);
  std::printf("[figure] E2E: %ld two-bit corruptions all detected; %ld of %ld three-bit ones pass the CRC (%.2f%%)\n", pairs, passed, triples,
              100.0 * static_cast<double>(passed) / static_cast<double>(triples));
}

/// A stream of sync frames with counters 0, 1, 2, ...
std::vector<Frame> sync_stream(int n) {
  E2eSender e2e;
  std::vector<Frame> frames;
  for (int i = 0; i < n; ++i) frames.push_back(encode(Sync{static_cast<std::uint32_t>(i)}, e2e));
  return frames;
}

TEST(E2e, CountsLossRepetitionAndReordering) {
  const std::vector<Frame> s = sync_stream(40);
  const std::uint16_t pid = protection_id(kIdSync);
  E2eReceiver rx(2);
  EXPECT_EQ(rx.check(s[0], pid, 0), E2eStatus::kFirst);
  EXPECT_EQ(rx.check(s[1], pid, 1), E2eStatus::kOk);
  EXPECT_EQ(rx.check(s[1], pid, 2), E2eStatus::kRepeated);  // repetition
  EXPECT_EQ(rx.check(s[3], pid, 3), E2eStatus::kOk);        // s[2] lost
  EXPECT_EQ(rx.counters().lost, 1U);
  EXPECT_EQ(rx.check(s[6], pid, 4), E2eStatus::kOk);  // two lost: still within max_lost
  EXPECT_EQ(rx.counters().lost, 3U);
  EXPECT_EQ(rx.check(s[5], pid, 5), E2eStatus::kWrongSequence);  // reordered: s[5] after s[6]
  EXPECT_EQ(rx.check(s[7], pid, 6), E2eStatus::kOk);             // the stream goes on from s[6]
  EXPECT_EQ(rx.check(s[11], pid, 7), E2eStatus::kWrongSequence);  // three lost: too many
  EXPECT_EQ(rx.check(s[12], pid, 8), E2eStatus::kFirst);          // and two in a row resynchronise
  EXPECT_EQ(rx.check(s[13], pid, 9), E2eStatus::kOk);
  // Across the counter's wrap (14 -> 0).
  for (int i = 14; i < 40; ++i) EXPECT_EQ(rx.check(s[static_cast<std::size_t>(i)], pid, 10), E2eStatus::kOk) << i;
  const E2eCounters& c = rx.counters();
  EXPECT_EQ(c.repeated, 1U);
  EXPECT_EQ(c.wrong_sequence, 2U);
  EXPECT_EQ(c.lost, 3U);
}

TEST(E2e, AStreamGoesStaleAfterItsTimeoutAndIsCountedOnce) {
  const std::vector<Frame> s = sync_stream(3);
  const std::uint16_t pid = protection_id(kIdSync);
  E2eReceiver rx;
  EXPECT_TRUE(rx.stale(0, 3));  // nothing yet
  rx.check(s[0], pid, 10);
  EXPECT_FALSE(rx.stale(13, 3));
  EXPECT_TRUE(rx.stale(14, 3));
  EXPECT_TRUE(rx.stale(15, 3));
  rx.check(s[1], pid, 16);
  EXPECT_FALSE(rx.stale(16, 3));
  EXPECT_TRUE(rx.stale(20, 3));
  EXPECT_EQ(rx.counters().stale, 2U);  // the wait for the first frame is not a fault
}

TEST(Quantize, RoundsSaturatesAndNeverWraps) {
  EXPECT_EQ(torque_command(1.2344), 1234);
  EXPECT_EQ(torque_command(1.2345), 1235);  // nearest (half away from zero)
  EXPECT_EQ(torque_command(-1.2345), -1235);
  EXPECT_EQ(torque_command(10.0), 10000);
  EXPECT_EQ(torque_command(1e9), 10000);  // the servo limit
  EXPECT_EQ(torque_command(-1e9), -10000);
  EXPECT_EQ(torque_command(std::numeric_limits<double>::quiet_NaN()), 0);
  EXPECT_EQ(quantize<std::int16_t>(4.0, kAngleLsb_rad), 32767);  // field range, not a wrap
  EXPECT_EQ(quantize<std::int16_t>(-4.0, kAngleLsb_rad), -32768);
  EXPECT_EQ(quantize<std::uint16_t>(-1.0, kForceLsb_N), 0);
  EXPECT_NEAR(dequantize(quantize<std::int16_t>(0.123456, kAngleLsb_rad), kAngleLsb_rad), 0.1235, 1e-12);
}

}  // namespace
}  // namespace boogie::can
