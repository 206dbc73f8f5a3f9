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
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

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
  const std::regex bo(R"(^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)\s*$)");
  const std::regex sg(
      R"(^\s+SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)\s*\[([^|]+)\|([^\]]+)\]\s*\"([^\"]*)\".*$)");
  const std::regex cycle(R"(^BA_\s+\"GenMsgCycleTime\"\s+BO_\s+(\d+)\s+(\d+)\s*;\s*$)");
  std::map<std::uint32_t, DbcMessage> messages;
  DbcMessage* current = nullptr;
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, bo)) {
      DbcMessage msg;
      msg.id = static_cast<std::uint32_t>(std::stoul(m[1]));
      msg.name = m[2];
      msg.length = std::stoi(m[3]);
      msg.sender = m[4];
      current = &(messages[msg.id] = msg);
    } else if (std::regex_match(line, m, sg)) {
      if (current == nullptr) throw std::runtime_error("SG_ outside a BO_: " + line);
      DbcSignal s;
      s.name = m[1];
      s.start_bit = std::stoi(m[2]);
      s.size = std::stoi(m[3]);
      s.little_endian = m[4] == "1";
      s.is_signed = m[5] == "-";
      s.factor = std::stod(m[6]);
      s.offset = std::stod(m[7]);
      s.min = std::stod(m[8]);
      s.max = std::stod(m[9]);
      s.unit = m[10];
      current->signals.push_back(s);
    } else if (std::regex_match(line, m, cycle)) {
      messages.at(static_cast<std::uint32_t>(std::stoul(m[1]))).cycle_time_ms = std::stoi(m[2]);
    } else if (line.empty() || line[0] != ' ') {
      current = nullptr;
    }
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
    if ((data[static_cast<std::size_t>(b / 8)] >> (b % 8)) & 1U) raw |= std::uint64_t{1} << i;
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
    const auto mask = static_cast<std::uint8_t>(1U << (b % 8));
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

}  // namespace boogie::test
