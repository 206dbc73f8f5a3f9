// What the firmware needs of a CAN controller: frames in (with the bus they came on), frames out.
// A port implements it: the Linux port over bus ports, the QEMU boards over a stimulus buffer
// (they have no CAN controller), a real MCU over its FDCAN peripheral.
#pragma once

#include <cstddef>

#include "boogie/common/can/frame.hpp"

namespace boogie::core {

class CanDriver {
 public:
  /// The next received frame and its bus, if one is waiting.
  virtual bool receive(can::Frame& frame, std::size_t& bus) = 0;
  /// Queues a frame for transmission on `bus`.
  virtual void send(std::size_t bus, const can::Frame& frame) = 0;

 protected:
  ~CanDriver() = default;
};

}  // namespace boogie::core
