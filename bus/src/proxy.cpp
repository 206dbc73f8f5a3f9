#include "boogie/bus/proxy.hpp"

#include <poll.h>

#include <algorithm>
#include <stdexcept>

#include "fault_injector.hpp"
#include "virtual_wire.hpp"

namespace boogie::bus {

struct FaultProxy::Bus {
  Bus(std::unique_ptr<Port> fw, std::unique_ptr<Port> plant, const FaultPlan& plan, std::size_t index, const BusSpec& s, std::uint64_t period_ns)
      : ports{std::move(fw), std::move(plant)}, spec(s), tick_period_ns(period_ns), faults(plan, index, s, period_ns) {}
  std::array<std::unique_ptr<Port>, 2> ports;  // by Side
  BusSpec spec;
  std::uint64_t tick_period_ns;
  LockStepClock clock;  // the model of the bus's clock
  FaultInjector faults;
  std::array<std::atomic<std::uint64_t>, 2> taken{};
  std::array<std::atomic<std::uint64_t>, 2> forwarded{};
  std::vector<WireFrame> batch;  // what one side had waiting
};

/// A verdict goes to the other side's segment (a babbler's frames to both).
struct FaultProxy::Sink final : FaultSink {
  explicit Sink(FaultProxy::Bus& b) : bus(b) {}
  void deliver(const WireFrame& w, int from) override { send(received_of(w), from); }
  void withhold(const WireFrame& notice, int from) override { send(received_of(notice), from); }
  void send(const Received& r, int from) {
    for (int side = 0; side < 2; ++side) {
      if (side == from) continue;
      bus.ports[static_cast<std::size_t>(side)]->forward(r);
      ++bus.forwarded[static_cast<std::size_t>(side)];
    }
  }
  FaultProxy::Bus& bus;
};

FaultProxy::FaultProxy(std::vector<std::unique_ptr<Port>> firmware_side, std::vector<std::unique_ptr<Port>> plant_side,
                       const std::vector<BusSpec>& specs, std::uint64_t tick_period_ns, const FaultPlan& plan) {
  if (firmware_side.size() != plant_side.size() || firmware_side.size() != specs.size() || specs.empty()) {
    throw std::invalid_argument("proxy: one port on each side and one spec for every bus");
  }
  if (tick_period_ns == 0) throw std::invalid_argument("proxy: the tick period must be positive");
  for (std::size_t i = 0; i < specs.size(); ++i) {
    buses_.push_back(std::make_unique<Bus>(std::move(firmware_side[i]), std::move(plant_side[i]), plan, i, specs[i], tick_period_ns));
  }
}

FaultProxy::~FaultProxy() = default;

std::uint64_t FaultProxy::taken(std::size_t bus, Side side) const { return buses_.at(bus)->taken[side].load(); }

std::uint64_t FaultProxy::forwarded(std::size_t bus, Side side) const { return buses_.at(bus)->forwarded[side].load(); }

FaultCounters FaultProxy::counters(std::size_t bus) const { return buses_.at(bus)->faults.counters(); }

void FaultProxy::run(const std::atomic<bool>& stop) {
  // Bounded batches: a side's frames are taken a handful at a time, so both sides keep moving.
  constexpr std::size_t kBatch = 64;
  std::vector<pollfd> fds;
  for (const auto& b : buses_) {
    for (const auto& p : b->ports) fds.push_back({p->fd(), POLLIN, 0});
  }
  Received r;
  while (!stop.load()) {
    bool held = false;  // frames a port took off its descriptor with the last message
    for (const auto& bp : buses_) {
      for (const auto& p : bp->ports) {
        p->flush();  // what the last pass forwarded
        held = held || p->holds_frames();
      }
    }
    if (!held && ::poll(fds.data(), fds.size(), 20) <= 0) continue;
    for (auto& bp : buses_) {
      Bus& b = *bp;
      Sink sink(b);
      for (std::size_t side = 0; side < 2; ++side) {
        b.batch.clear();
        while (b.batch.size() < kBatch && b.ports[side]->receive(r, 0)) b.batch.push_back(to_wire(r));
        for (std::size_t i = 0; i < b.batch.size(); ++i) {
          const WireFrame& w = b.batch[i];
          if ((w.flags & (kWireWithheld | kWireLate)) != 0) {
            sink.send(received_of(w), static_cast<int>(side));  // marked by a faulty segment upstream: passed on, no second fault
          } else {
            const std::uint64_t start = b.clock.carry(w, b.spec, b.tick_period_ns);
            b.faults.pass(w, static_cast<int>(side), start, b.clock.now_ns, i + 1 < b.batch.size(), sink);
          }
          ++b.taken[side];
        }
      }
    }
  }
}

}  // namespace boogie::bus
