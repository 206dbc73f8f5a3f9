// A reader for the subset of the DBC format that common/can/boogie.dbc uses: BO_ (messages),
// SG_ (signals, Intel or Motorola byte order, signed or not, factor/offset/range/unit) and the
// GenMsgCycleTime attribute; and packing/unpacking of a signal's raw bits. Hand-written because
// no DBC library is packaged for Debian 12 (cantools is on PyPI only); tests only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "boogie/common/can/protocol.hpp"

namespace boogie::test {

struct DbcSignal {
  std::string name;
  int start_bit = 0;  ///< Intel: the LSB's bit number (byte·8 + bit)
  int size = 0;
  bool little_endian = true;
  bool is_signed = false;
  double factor = 1.0;
  double offset = 0.0;
  double min = 0.0;
  double max = 0.0;
  std::string unit;
};

struct DbcMessage {
  std::uint32_t id = 0;
  std::string name;
  int length = 0;
  std::string sender;
  std::vector<DbcSignal> signals;
  int cycle_time_ms = 0;  ///< 0: event message

  const DbcSignal& signal(const std::string& n) const {
    for (const DbcSignal& s : signals) {
      if (s.name == n) return s;
    }
    throw std::runtime_error("message " + name + " has no signal " + n);
  }
};

inline std::map<std::uint32_t, DbcMessage> read_dbc(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::map<std::uint32_t, DbcMessage> messages;
  DbcMessage* current = nullptr;
  std::string line;
  while (std::getline(in, line)) {
    unsigned id = 0;
    int number = 0;
    char name[128] = {};
    char sender[128] = {};
    if (std::sscanf(line.c_str(), "BO_ %u %127[^:]: %d %127s", &id, name, &number, sender) == 4) {
      DbcMessage msg;
      msg.id = id;
      msg.name = name;
      msg.length = number;
      msg.sender = sender;
      current = &(messages[msg.id] = msg);
      continue;
    }
    DbcSignal sig;
    char order = 0;
    char sign = 0;
    if (std::sscanf(line.c_str(), " SG_ %127s : %d|%d@%c%c (%lf,%lf) [%lf|%lf]", name, &sig.start_bit, &sig.size, &order, &sign,
                    &sig.factor, &sig.offset, &sig.min, &sig.max) == 9) {
      if (current == nullptr) throw std::runtime_error("SG_ outside a BO_: " + line);
      sig.name = name;
      sig.little_endian = order == '1';
      sig.is_signed = sign == '-';
      const auto q0 = line.find('"');
      const auto q1 = q0 == std::string::npos ? std::string::npos : line.find('"', q0 + 1);
      if (q1 == std::string::npos) throw std::runtime_error("SG_ without a unit: " + line);
      sig.unit = line.substr(q0 + 1, q1 - q0 - 1);
      current->signals.push_back(sig);
      continue;
    }
    if (std::sscanf(line.c_str(), "BA_ \"GenMsgCycleTime\" BO_ %u %d;", &id, &number) == 2) {
      messages.at(id).cycle_time_ms = number;
      continue;
    }
    if (line.empty() || line[0] != ' ') current = nullptr;
  }
  return messages;
}

/// The bit numbers a signal occupies, LSB first.
inline std::vector<int> dbc_bits(const DbcSignal& s) {
  std::vector<int> bits;
  int b = s.start_bit;
  for (int i = 0; i < s.size; ++i) {
    bits.push_back(b);
    if (s.little_endian) {
      ++b;
    } else {
      b = (b % 8 == 0) ? b + 15 : b - 1;  // Motorola: start is the MSB; walk towards the LSB
    }
  }
  if (!s.little_endian) std::reverse(bits.begin(), bits.end());
  return bits;
}

template <class Bytes>
std::int64_t dbc_raw(const Bytes& data, const DbcSignal& s) {
  std::uint64_t raw = 0;
  const std::vector<int> bits = dbc_bits(s);
  for (std::size_t i = 0; i < bits.size(); ++i) {
    const int b = bits[i];
    const unsigned byte = data[static_cast<std::size_t>(b / 8)];
    if (((byte >> static_cast<unsigned>(b % 8)) & 1U) != 0U) raw |= std::uint64_t{1} << i;
  }
  if (s.is_signed && s.size < 64 && ((raw >> (s.size - 1)) & 1U)) raw |= ~std::uint64_t{0} << s.size;
  return static_cast<std::int64_t>(raw);
}

template <class Bytes>
double dbc_physical(const Bytes& data, const DbcSignal& s) {
  return static_cast<double>(dbc_raw(data, s)) * s.factor + s.offset;
}

template <class Bytes>
void dbc_put_raw(Bytes& data, const DbcSignal& s, std::int64_t raw) {
  const std::vector<int> bits = dbc_bits(s);
  for (std::size_t i = 0; i < bits.size(); ++i) {
    const int b = bits[i];
    auto& byte = data[static_cast<std::size_t>(b / 8)];
    const auto mask = static_cast<std::uint8_t>(1U << static_cast<unsigned>(b % 8));
    if ((static_cast<std::uint64_t>(raw) >> i) & 1U) {
      byte = static_cast<std::uint8_t>(byte | mask);
    } else {
      byte = static_cast<std::uint8_t>(byte & ~mask);
    }
  }
}

/// The raw value a physical one packs to (rounded), as a DBC tool would compute it.
inline std::int64_t dbc_raw_of(const DbcSignal& s, double physical) {
  return static_cast<std::int64_t>(std::llround((physical - s.offset) / s.factor));
}

/// Physical values by DBC signal name.
using DbcSignals = std::map<std::string, double>;

inline constexpr const char* kDbcJointNames[3] = {"Hip", "Knee", "Ankle"};
inline constexpr const char* kDbcImuNames[3][3] = {{"Roll", "Pitch", "Yaw"}, {"RateX", "RateY", "RateZ"}, {"AccelX", "AccelY", "AccelZ"}};

/// The codec's reading of `f` (message `m`) by DBC signal name, CRC and counter apart; `decoded`:
/// whether the codec accepted the frame.
inline DbcSignals codec_signals(const can::MessageSpec& m, const can::Frame& f, bool& decoded) {
  using namespace can;
  DbcSignals out;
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
      for (std::size_t j = 0; j < 3; ++j) out[std::string("Tau_") + kDbcJointNames[j]] = c.tau[j] * kTorqueLsb_Nm;
      break;
    }
    case Kind::kHostMode: {
      HostMode h;
      ok = decode(f, h);
      out = {{"Mode", static_cast<double>(h.mode)}, {"Gait", h.gait}};
      break;
    }
    case Kind::kHostMotion: {
      HostMotion h;
      ok = decode(f, h);
      out = {{"Vx", h.vx * kSpeedLsb_mps}, {"Vy", h.vy * kSpeedLsb_mps}, {"Wz", h.wz * kRateLsb_rad_s}};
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
      for (std::size_t a = 0; a < 3; ++a) out[kDbcImuNames[k][a]] = t.v[a] * lsb;
      break;
    }
    case Kind::kHeartbeat: {
      Heartbeat h;
      ok = decode(f, h);
      out = {{"State", static_cast<double>(h.state)}, {"NodeId", static_cast<double>(h.node)}, {"Flags", h.flags}};
      break;
    }
  }
  decoded = ok;
  return out;
}


}  // namespace boogie::test
