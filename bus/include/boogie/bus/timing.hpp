// How long a CAN frame occupies the bus, worst case (every stuff bit that can occur).
#pragma once

#include <cstddef>

namespace boogie::bus {

/// Classic CAN 2.0A (11-bit id) with n data bytes: 47 + 8n bits plus up to ⌊(33 + 8n)/4⌋ stuff
/// bits (SOF to CRC, 34 + 8n bits, can need one after every four equal ones). The 47 include
/// the 3-bit interframe space.
constexpr long classic_frame_bits(std::size_t n) {
  const long data = 8 * static_cast<long>(n);
  return 47 + data + (33 + data) / 4;
}

/// The bits of a CAN FD base frame (11-bit id) with n data bytes (n one of the FD lengths),
/// split by the bit rate they are sent at (ISO 11898-1:2015):
/// - nominal rate: SOF, id, RRS, IDE, FDF, res, BRS (17 bits) and their worst dynamic stuff bits
///   ⌊16/4⌋ = 4; ACK slot and delimiter, EOF and the interframe space (12);
/// - data rate: ESI and DLC (5), the data, the dynamic stuff bits up to the end of the data
///   (⌊(21 + 8n)/4⌋ in all, less the 4 above), the stuff count (4), the CRC (17 bits up to 16
///   data bytes, 21 above), its fixed stuff bits (one before the stuff count and one after every
///   4 bits: 6 or 7) and the CRC delimiter (1).
struct FdFrameBits {
  long nominal = 0;
  long data = 0;
};

constexpr FdFrameBits fd_frame_bits(std::size_t n) {
  const long d = 8 * static_cast<long>(n);
  const long crc = n <= 16 ? 17 : 21;
  const long fixed_stuff = (4 + crc + 3) / 4;
  const long dynamic_stuff = (21 + d) / 4 - 4;
  return {17 + 4 + 12, 5 + d + dynamic_stuff + 4 + crc + fixed_stuff + 1};
}

/// Seconds on the bus: classic at `nominal_bps`; FD with its two rates.
constexpr double classic_frame_s(std::size_t n, double nominal_bps) {
  return static_cast<double>(classic_frame_bits(n)) / nominal_bps;
}
constexpr double fd_frame_s(std::size_t n, double nominal_bps, double data_bps) {
  const FdFrameBits b = fd_frame_bits(n);
  return static_cast<double>(b.nominal) / nominal_bps + static_cast<double>(b.data) / data_bps;
}

}  // namespace boogie::bus
