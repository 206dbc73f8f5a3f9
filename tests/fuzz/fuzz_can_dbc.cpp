// Feeds: payloads of every message common/can/boogie.dbc describes (a message picked by the
// first byte, then its bytes) to the codec's decoder and to the DBC's signal definitions.
// Finding: a crash or sanitizer report, or a signal the two read differently (or the CRC check).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "boogie/common/can/protocol.hpp"
#include "dbc.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace boogie;
using namespace boogie::can;
using Signals = std::map<std::string, double>;  // physical values by DBC signal name

const char* const kJoint[3] = {"Hip", "Knee", "Ankle"};
const char* const kImuNames[3][3] = {{"Roll", "Pitch", "Yaw"}, {"RateX", "RateY", "RateZ"}, {"AccelX", "AccelY", "AccelZ"}};

/// The codec's reading of `f` (message `m`) by DBC signal name, CRC and counter apart.
Signals decode_by_codec(const MessageSpec& m, const Frame& f) {
  Signals out;
  bool ok = false;
  switch (m.kind) {
    case Kind::kEStop: {
      EStop s;
      ok = decode(f, s);
      out = {{"Reason", s.reason}, {"Source", static_cast<double>(s.source)}};
      break;
    }
    case Kind::kSync: {
      Sync s;
      ok = decode(f, s);
      out = {{"Tick", static_cast<double>(s.tick)}};
      break;
    }
    case Kind::kLegCommand: {
      LegCommand c;
      ok = decode(f, c);
      out = {{"Enable", c.enable ? 1.0 : 0.0}, {"TickMod8", c.tick_mod8}};
      for (std::size_t j = 0; j < 3; ++j) out[std::string("Tau_") + kJoint[j]] = c.tau[j] * kTorqueLsb_Nm;
      break;
    }
    case Kind::kHostMode: {
      HostMode h;
      ok = decode(f, h);
      out = {{"Mode", static_cast<double>(h.mode)}, {"Gait", h.gait}, {"Mu", h.mu * kAmplitudeLsb}, {"ThetaHk", h.theta_hk * kLagLsb_rad}};
      break;
    }
    case Kind::kHostParameter: {
      HostParameter h;
      ok = decode(f, h);
      out = {{"ParameterId", h.parameter}, {"Value", h.value * kParameterLsb}};
      break;
    }
    case Kind::kServoFeedback: {
      ServoFeedback s;
      ok = decode(f, s);
      out = {{"Status", s.status}, {"Angle", s.angle * kAngleLsb_rad}, {"Velocity", s.velocity * kRateLsb_rad_s}, {"Torque", s.torque * kTorqueLsb_Nm}};
      break;
    }
    case Kind::kFoot: {
      Foot s;
      ok = decode(f, s);
      out = {{"Contact", s.contact ? 1.0 : 0.0}, {"Force", s.force * kForceLsb_N}};
      break;
    }
    case Kind::kImuAttitude:
    case Kind::kImuRate:
    case Kind::kImuAccel: {
      const std::size_t k = m.id - kIdImuAttitude;
      const double lsb = k == 0 ? kAngleLsb_rad : (k == 1 ? kRateLsb_rad_s : kAccelLsb_mps2);
      ImuTriple t;
      ok = decode(f, t);
      for (std::size_t a = 0; a < 3; ++a) out[kImuNames[k][a]] = t.v[a] * lsb;
      break;
    }
    case Kind::kHeartbeat: {
      Heartbeat h;
      ok = decode(f, h);
      out = {{"State", static_cast<double>(h.state)}, {"NodeId", static_cast<double>(h.node)}, {"Flags", h.flags}};
      break;
    }
  }
  if (!ok) boogie::fuzz::finding("the codec refuses a frame of the message's id and length");
  return out;
}

}  // namespace

// Input: byte 0 picks the message (mod the table's 47), the next bytes are its payload (missing
// ones zero). Byte 0's top bit: write the right CRC, so that the E2E check must accept the frame.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto dbc = test::read_dbc(BOOGIE_DBC_PATH);
  if (size == 0) return 0;
  const MessageSpec& m = kMessages[(data[0] & 0x7FU) % kMessages.size()];
  const test::DbcMessage& d = dbc.at(m.id);
  Frame f;
  f.id = m.id;
  f.len = m.len;
  for (std::size_t i = 0; i < f.len && i + 1 < size; ++i) f.data[i] = data[i + 1];
  const bool right_crc = (data[0] & 0x80U) != 0;
  if (right_crc) f.data[0] = e2e_crc(f, protection_id(f.id));

  const Signals codec = decode_by_codec(m, f);
  if (codec.size() + 2 != d.signals.size()) boogie::fuzz::finding("the DBC and the codec have different signals");
  for (const auto& [name, value] : codec) {
    const double dbc_value = test::dbc_physical(f.data, d.signal(name));
    if (!(std::abs(dbc_value - value) <= 1e-9 * std::max(1.0, std::abs(value)))) boogie::fuzz::finding("a signal reads differently in the DBC");
  }
  if (test::dbc_raw(f.data, d.signal("CRC")) != f.data[0]) boogie::fuzz::finding("the DBC's CRC signal is not byte 0");
  if (test::dbc_raw(f.data, d.signal("Counter")) != e2e_counter(f)) boogie::fuzz::finding("the DBC's counter is not the codec's");
  E2eReceiver rx;
  const E2eStatus st = rx.check(f, protection_id(f.id), 0);
  const bool accepted = st == E2eStatus::kFirst;
  if (right_crc && e2e_counter(f) < kCounterModulo && !accepted) boogie::fuzz::finding("E2E refuses a frame with the right CRC");
  if (accepted && f.data[0] != e2e_crc(f, protection_id(f.id))) boogie::fuzz::finding("E2E accepts a wrong CRC");
  return 0;
}
