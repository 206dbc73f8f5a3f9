// A CAN driver over vectors (core::CanDriver), for the runner's tests: frames to hand out, each
// with its bus, and the frames sent with theirs.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "boogie/common/can/frame.hpp"
#include "boogie/core/can_driver.hpp"

namespace boogie::test {

struct VectorCan {
  std::vector<std::pair<can::Frame, std::size_t>> inbox;
  std::size_t next = 0;
  std::vector<std::pair<can::Frame, std::size_t>> sent;
  const can::Frame* receive(std::size_t& bus) {
    if (next == inbox.size()) return nullptr;
    bus = inbox[next].second;
    return &inbox[next++].first;
  }
  void send(std::size_t bus, const can::Frame& f) { sent.emplace_back(f, bus); }
};
static_assert(core::CanDriver<VectorCan>);

}  // namespace boogie::test
