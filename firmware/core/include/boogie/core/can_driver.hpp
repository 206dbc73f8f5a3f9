// What the firmware needs of a CAN controller: the frames received since it last asked (with
// the bus each came on), and a way to send. A concept, not a base class: the tick calls the
// driver once per frame, and on the MCU a virtual call per frame is a share of the budget.
//
// Who implements it:
//  - the Linux port (fw::PortsCan, over bus ports: SocketCAN, the virtual or the local bus);
//  - the QEMU boards (mps2::StimulusCan: a recorded run's frames in memory, as they have no CAN
//    controller) and the MCU tests' pattern driver;
//  - a real MCU, over its FDCAN peripheral's receive FIFO and transmit buffers.
#pragma once

#include <concepts>
#include <cstddef>

#include "boogie/common/can/frame.hpp"

namespace boogie::core {

template <class D>
concept CanDriver = requires(D& driver, std::size_t& bus, std::size_t to_bus, const can::Frame& frame) {
  /// The next received frame, and its bus in `bus`; null when none is waiting. The frame stays
  /// valid until the next call (a receive FIFO's element is read in place).
  { driver.receive(bus) } -> std::same_as<const can::Frame*>;
  /// Queues `frame` for transmission on bus `to_bus`.
  driver.send(to_bus, frame);
};

}  // namespace boogie::core
