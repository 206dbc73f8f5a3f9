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
using Signals = test::DbcSignals;

/// The codec's reading of `f` (message `m`); refusing a frame of its own id and length is a finding.
Signals decode_by_codec(const MessageSpec& m, const Frame& f) {
  bool decoded = false;
  Signals out = test::codec_signals(m, f, decoded);
  if (!decoded) boogie::fuzz::finding("the codec refuses a frame of the message's id and length");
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
