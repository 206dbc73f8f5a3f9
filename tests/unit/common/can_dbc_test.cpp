// common/can/boogie.dbc against the codec, both ways: every message the codec encodes decodes
// from the DBC's description to the same values, and every frame packed from the DBC's
// description decodes with the codec to the values packed.
#include <cmath>
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "boogie/common/can/protocol.hpp"
#include "boogie/common/can/quantize.hpp"
#include "dbc.hpp"

namespace boogie::can {
namespace {

using Signals = test::DbcSignals;

const std::map<std::uint32_t, test::DbcMessage>& dbc() {
  static const auto messages = test::read_dbc(BOOGIE_DBC_PATH);
  return messages;
}

constexpr auto& kJoint = test::kDbcJointNames;
constexpr auto& kImuNames = test::kDbcImuNames;

/// Random contents for the message with table entry `m`, encoded by the codec, and the physical
/// values its signals must show (without CRC and counter, checked separately).
Frame encode_random(const MessageSpec& m, std::mt19937& rng, E2eSender& e2e, Signals& expect) {
  const auto i16 = [&] { return static_cast<std::int16_t>(static_cast<int>(rng() % 65536U) - 32768); };
  switch (m.kind) {
    case Kind::kEStop: {
      const EStop s{Node::kFirmware, static_cast<std::uint8_t>(rng() % 256U)};
      expect = {{"Reason", s.reason}, {"Source", static_cast<double>(s.source)}};
      return encode(s, e2e);
    }
    case Kind::kSync: {
      const Sync s{static_cast<std::uint32_t>(rng())};
      expect = {{"Tick", static_cast<double>(s.tick)}};
      return encode(s, e2e);
    }
    case Kind::kLegCommand: {
      LegCommand c{static_cast<std::uint8_t>(m.id - kIdLegCommand), (rng() & 1U) != 0, {}, static_cast<std::uint8_t>(rng() % 8U)};
      expect = {{"Enable", c.enable ? 1.0 : 0.0}, {"TickMod8", c.tick_mod8}};
      for (std::size_t j = 0; j < 3; ++j) {
        c.tau[j] = torque_command(std::uniform_real_distribution<double>(-10.0, 10.0)(rng));
        expect[std::string("Tau_") + kJoint[j]] = c.tau[j] * kTorqueLsb_Nm;
      }
      return encode(c, e2e);
    }
    case Kind::kHostMode: {
      const HostMode h{static_cast<HostModeKind>(rng() % kHostModeCount), static_cast<std::uint8_t>(rng() % 3U)};
      expect = {{"Mode", static_cast<double>(h.mode)}, {"Gait", h.gait}};
      return encode(h, e2e);
    }
    case Kind::kHostMotion: {
      const HostMotion h{i16(), i16(), i16()};
      expect = {{"Vx", h.vx * kSpeedLsb_mps}, {"Vy", h.vy * kSpeedLsb_mps}, {"Wz", h.wz * kRateLsb_rad_s}};
      return encode(h, e2e);
    }
    case Kind::kServoFeedback: {
      const ServoFeedback f{static_cast<std::uint8_t>(m.id - kIdServoFeedback), static_cast<std::uint8_t>(rng() % 16U), i16(), i16(), i16()};
      expect = {{"Status", f.status},
                {"Angle", f.angle * kAngleLsb_rad},
                {"Velocity", f.velocity * kRateLsb_rad_s},
                {"Torque", f.torque * kTorqueLsb_Nm}};
      return encode(f, e2e);
    }
    case Kind::kFoot: {
      const Foot f{static_cast<std::uint8_t>(m.id - kIdFoot), (rng() & 1U) != 0, static_cast<std::uint16_t>(rng())};
      expect = {{"Contact", f.contact ? 1.0 : 0.0}, {"Force", f.force * kForceLsb_N}};
      return encode(f, e2e);
    }
    case Kind::kImuAttitude:
    case Kind::kImuRate:
    case Kind::kImuAccel: {
      const std::size_t k = m.id - kIdImuAttitude;
      const double lsb = k == 0 ? kAngleLsb_rad : (k == 1 ? kRateLsb_rad_s : kAccelLsb_mps2);
      ImuTriple t;
      expect.clear();
      for (std::size_t a = 0; a < 3; ++a) {
        t.v[a] = i16();
        expect[kImuNames[k][a]] = t.v[a] * lsb;
      }
      return encode(m.id, t, e2e);
    }
    case Kind::kHeartbeat: {
      const Heartbeat h{m.sender, static_cast<NodeState>(rng() % 4U), static_cast<std::uint8_t>(rng() % 256U)};
      expect = {{"State", static_cast<double>(h.state)}, {"NodeId", static_cast<double>(h.node)}, {"Flags", h.flags}};
      return encode(h, e2e);
    }
  }
  return {};
}

/// The codec's reading of a frame, by DBC signal name (the inverse of encode_random's `expect`).
Signals decode_by_codec(const MessageSpec& m, const Frame& f) {
  bool decoded = false;
  Signals out = test::codec_signals(m, f, decoded);
  EXPECT_TRUE(decoded) << "message 0x" << std::hex << m.id;
  return out;
}

TEST(CanDbc, DescribesEveryMessageOfTheCodecAndNothingElse) {
  ASSERT_EQ(dbc().size(), kMessageCount);
  for (const MessageSpec& m : kMessages) {
    ASSERT_EQ(dbc().count(m.id), 1U) << "id " << m.id << " missing from the DBC";
    const test::DbcMessage& d = dbc().at(m.id);
    EXPECT_EQ(d.length, m.len) << d.name;
    // The DBC's cycle time is in ms: control ticks at the default 1 kHz; 0 marks an event message.
    EXPECT_EQ(d.cycle_time_ms, m.periodic ? m.period_ticks : 0) << d.name;
    EXPECT_EQ(d.signal("CRC").start_bit, 0) << d.name;
    EXPECT_EQ(d.signal("CRC").size, 8) << d.name;
    EXPECT_EQ(d.signal("Counter").start_bit, 8) << d.name;
    EXPECT_EQ(d.signal("Counter").size, 4) << d.name;
    for (const test::DbcSignal& s : d.signals) {
      EXPECT_LE(s.start_bit + s.size, 8 * d.length) << d.name << "." << s.name;
    }
  }
}

TEST(CanDbc, CodecFramesDecodeFromTheDbc) {
  std::mt19937 rng(3);
  E2eSender e2e;
  for (int round = 0; round < 50; ++round) {
    for (const MessageSpec& m : kMessages) {
      Signals expect;
      const Frame f = encode_random(m, rng, e2e, expect);
      const test::DbcMessage& d = dbc().at(m.id);
      ASSERT_EQ(d.signals.size(), expect.size() + 2) << d.name;  // + CRC and counter
      for (const auto& [name, value] : expect) {
        EXPECT_NEAR(test::dbc_physical(f.data, d.signal(name)), value, 1e-9) << d.name << "." << name;
      }
      EXPECT_EQ(test::dbc_raw(f.data, d.signal("CRC")), f.data[0]);
      EXPECT_EQ(test::dbc_raw(f.data, d.signal("Counter")), e2e_counter(f));
    }
  }
}

TEST(CanDbc, DbcPackedFramesDecodeWithTheCodec) {
  std::mt19937 rng(5);
  for (int round = 0; round < 50; ++round) {
    for (const MessageSpec& m : kMessages) {
      const test::DbcMessage& d = dbc().at(m.id);
      Frame f;
      f.id = static_cast<std::uint16_t>(m.id);
      f.len = static_cast<std::uint8_t>(d.length);
      Signals packed;
      for (const test::DbcSignal& s : d.signals) {
        if (s.name == "CRC") continue;
        // A random raw value within the DBC's stated range.
        const std::int64_t lo = test::dbc_raw_of(s, s.min);
        const std::int64_t hi = test::dbc_raw_of(s, s.max);
        const std::int64_t raw = lo + static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(hi - lo + 1));
        test::dbc_put_raw(f.data, s, raw);
        packed[s.name] = static_cast<double>(raw) * s.factor + s.offset;
      }
      f.data[0] = e2e_crc(f, protection_id(f.id));
      E2eReceiver rx;
      EXPECT_EQ(rx.check(f, protection_id(f.id), 0), E2eStatus::kFirst) << d.name;
      const Signals got = decode_by_codec(m, f);
      for (const auto& [name, value] : got) {
        EXPECT_NEAR(value, packed.at(name), 1e-9) << d.name << "." << name;
      }
      EXPECT_EQ(got.size() + 2, d.signals.size()) << d.name;
    }
  }
}

}  // namespace
}  // namespace boogie::can
