// Feeds: CAN frames (any id, length 0-64, classic or FD, on any bus; the E2E CRC optionally made
// right) to every codec decoder, the firmware's node (float and double) and the plant's nodes.
// Finding: a crash or sanitizer report, or a decoded message that does not re-encode to its frame.
#include <array>
#include <cstddef>
#include <cstdint>

#include "boogie/bus/topology.hpp"
#include "boogie/common/can/e2e.hpp"
#include "boogie/common/can/protocol.hpp"
#include "boogie/core/firmware_node.hpp"
#include "boogie/nodes/plant_nodes.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace boogie;
using can::Frame;

/// The codec's payload bytes of `a` and `b` agree (bytes 2..len-1, and the nibble bits `nibble_mask`).
void same_payload(const Frame& a, const Frame& b, std::uint8_t nibble_mask, const char* what) {
  if (a.id != b.id || a.len != b.len) boogie::fuzz::finding(what);
  for (std::size_t i = can::kE2eBytes; i < a.len; ++i) {
    if (a.data[i] != b.data[i]) boogie::fuzz::finding(what);
  }
  if (((can::e2e_nibble(a) ^ can::e2e_nibble(b)) & nibble_mask) != 0) boogie::fuzz::finding(what);
}

/// Every decoder on `f`; what one accepts must encode back to the same payload (the E2E bytes
/// are the sender's, not compared).
void decode_all(const Frame& f) {
  if (can::EStop m; can::decode(f, m)) {
    can::E2eSender s;
    same_payload(f, can::encode(m, s), 0, "e-stop does not round-trip");
  }
  if (can::Sync m; can::decode(f, m)) {
    can::E2eSender s;
    same_payload(f, can::encode(m, s), 0, "sync does not round-trip");
  }
  if (can::LegCommand m; can::decode(f, m)) {
    can::E2eSender s;
    same_payload(f, can::encode(m, s), 0xF, "leg command does not round-trip");
  }
  if (can::HostMode m; can::decode(f, m)) {
    can::E2eSender s;
    same_payload(f, can::encode(m, s), 0xF, "host mode does not round-trip");
  }
  if (can::HostMotion m; can::decode(f, m)) {
    can::E2eSender s;
    same_payload(f, can::encode(m, s), 0, "host motion does not round-trip");
  }
  if (can::ServoFeedback m; can::decode(f, m)) {
    can::E2eSender s;
    same_payload(f, can::encode(m, s), 0xF, "servo feedback does not round-trip");
  }
  if (can::Foot m; can::decode(f, m)) {
    can::E2eSender s;
    same_payload(f, can::encode(m, s), 0x1, "foot does not round-trip");
  }
  if (can::ImuTriple m; can::decode(f, m)) {
    can::E2eSender s;
    same_payload(f, can::encode(f.id, m, s), 0, "IMU triple does not round-trip");
  }
  if (can::Heartbeat m; can::decode(f, m)) {
    // The id names the node too; the payload's node byte may disagree with it (the firmware
    // reads neither), so only the node state is compared.
    if (static_cast<std::uint8_t>(m.state) != can::e2e_nibble(f)) boogie::fuzz::finding("heartbeat state does not round-trip");
  }
  if (const can::MessageSpec* m = can::find_message(f.id); m != nullptr && can::kMessages[can::message_index(f.id)].id != f.id) {
    boogie::fuzz::finding("message_index disagrees with find_message");
  }
}

}  // namespace

// Input: frames, each a 3-byte header and its data. Header: id low byte; id high bits 0-2, bus
// bits 3-5, bit 6 "write the right E2E CRC", bit 7 FD; length (bits 0-6, mod 65), bit 7 "a tick
// passes after this frame".
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bus::Topology topology = bus::Topology::default_fd();
  core::FirmwareNode<float> fw_float;
  core::FirmwareNode<double> fw_double;
  nodes::PlantNodes plant(topology);
  can::E2eReceiver rx_any;
  std::uint32_t tick = 1;
  std::size_t at = 0;
  while (size - at >= 3) {
    Frame f;
    f.id = static_cast<std::uint16_t>(data[at] | ((data[at + 1] & 0x7U) << 8));
    const std::size_t bus = (data[at + 1] >> 3) & 0x7U;
    const bool protect = (data[at + 1] & 0x40U) != 0;
    f.fd = (data[at + 1] & 0x80U) != 0;
    f.len = static_cast<std::uint8_t>((data[at + 2] & 0x7FU) % (can::kFdMaxData + 1));
    const bool advance = (data[at + 2] & 0x80U) != 0;
    at += 3;
    for (std::size_t i = 0; i < f.len && at < size; ++i) f.data[i] = data[at++];
    if (protect && f.len >= can::kE2eBytes) f.data[0] = can::e2e_crc(f, can::protection_id(f.id));

    decode_all(f);
    (void)rx_any.check(f, can::protection_id(f.id), tick);
    fw_float.on_frame(f, bus, tick);
    fw_double.on_frame(f, bus, tick);
    plant.on_frame(f, tick);
    if (advance) {
      fw_float.supervise(tick);
      fw_double.supervise(tick);
      (void)fw_float.commands(fw_float.body().tau_Nm);
      (void)fw_double.commands(fw_double.body().tau_Nm);
      (void)fw_float.heartbeat();
      (void)plant.commands_complete(tick);
      (void)plant.torques(tick);
      ++tick;
    }
  }
  (void)fw_float.counters();
  (void)plant.counters();
  (void)rx_any.stale(tick, 3);
  return 0;
}
