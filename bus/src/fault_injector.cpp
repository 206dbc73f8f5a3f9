#include "fault_injector.hpp"

#include <algorithm>

#include "boogie/common/can/protocol.hpp"

namespace boogie::bus {

FaultInjector::FaultInjector(const FaultPlan& plan, std::size_t bus_index, const BusSpec& spec, std::uint64_t tick_period_ns)
    : plan_(plan), bus_(bus_index), spec_(spec), tick_period_ns_(tick_period_ns) {}

FaultCounters FaultInjector::counters() const {
  std::lock_guard<std::mutex> lock(counters_mutex_);
  return counters_;
}

void FaultInjector::count(std::uint64_t FaultCounters::*field, std::uint64_t n) {
  std::lock_guard<std::mutex> lock(counters_mutex_);
  counters_.*field += n;
}

void FaultInjector::withhold(const WireFrame& w, int from, std::uint64_t t_ns, FaultSink& sink) {
  count(&FaultCounters::notices);
  WireFrame notice{};
  notice.id = w.id;
  notice.flags = static_cast<std::uint8_t>((w.flags & kWireFd) | kWireWithheld);
  notice.t_ns = t_ns;
  sink.withhold(notice, from);
}

void FaultInjector::pass(const WireFrame& w, int from, std::uint64_t start_ns, std::uint64_t end_ns, bool next_follows, FaultSink& sink) {
  const bool held_now = decide(w, from, start_ns, end_ns, next_follows, sink);
  if (held_ && !held_now) {  // the frame a reorder held back comes after this one
    const auto [h, h_from] = *held_;
    held_.reset();
    sink.deliver(h, h_from);
  }
}

bool FaultInjector::decide(WireFrame out, int from, std::uint64_t start_ns, std::uint64_t end_ns, bool next_follows, FaultSink& sink) {
  const FaultPlan& f = plan_;
  out.t_ns = end_ns;
  const std::optional<std::uint32_t> sync = sync_tick(out);
  if (sync) {  // the time master's tick, read before any fault touches the frame
    tick_ = *sync;
    occurrence_.clear();
  }
  const std::uint32_t nth = occurrence_[out.id]++;
  const auto u = [&](std::uint64_t salt) {
    return fault_uniform(f.seed, (static_cast<std::uint64_t>(bus_) << 16) | out.id, static_cast<std::uint64_t>(tick_ + 1), nth, salt);
  };
  const double t_s = static_cast<double>(start_ns) * 1e-9;
  const std::uint64_t tick_end_ns = static_cast<std::uint64_t>(tick_ + 1) * tick_period_ns_;
  // 1. Windows: the bus off, a babbler holding it, a servo node stopped (the frames the message
  //    table says its leg's node sends: the joints' feedback and the heartbeat).
  const can::MessageSpec* message = can::find_message(out.id);
  const std::size_t leg = message != nullptr ? can::servo_leg(message->sender) : robot::kNumLegs;
  bool held = false;
  if (any_covers(f.bus_off, bus_, t_s)) {
    count(&FaultCounters::off);
    withhold(out, from, end_ns, sink);
  } else if (any_covers(f.babble, bus_, t_s)) {
    count(&FaultCounters::starved);
    withhold(out, from, end_ns, sink);
    if (sync) {  // the babbler's frames, back to back for the whole tick, every node hears them
      WireFrame babble{};
      babble.id = 0x000;
      babble.len = 8;
      babble.flags = spec_.kind == BusKind::kFd ? kWireFd : 0;
      const std::uint64_t each_ns = wire_frame_ns(babble, spec_);
      const std::uint64_t frames = tick_period_ns_ / each_ns;
      count(&FaultCounters::babble_frames, frames);
      for (std::uint64_t i = 0; i < frames; ++i) {
        for (std::size_t k = 0; k < 8; ++k) babble.data[k] = static_cast<std::uint8_t>(256.0 * u(100 + i * 8 + k));
        babble.t_ns = end_ns + (i + 1) * each_ns;
        sink.deliver(babble, -1);
      }
    }
  } else if (leg < robot::kNumLegs && any_covers(f.servo_stop, leg, t_s)) {
    count(&FaultCounters::silenced);
    withhold(out, from, end_ns, sink);
  } else if (burst_left_ > 0 || u(1) < f.burst) {
    // 2. Losses: a burst in progress or starting here, or a random one.
    burst_left_ = burst_left_ > 0 ? burst_left_ - 1 : f.burst_frames - 1;
    count(&FaultCounters::lost);
    withhold(out, from, end_ns, sink);
  } else if (u(2) < f.loss) {
    count(&FaultCounters::lost);
    withhold(out, from, end_ns, sink);
  } else if (u(4) < f.corrupt && out.len > 0) {
    // 3. What reaches the nodes, and how — one fault a frame: corrupted after the CRC (the E2E
    //    check must catch it), late, twice, or out of order.
    const std::uint32_t bits = 1 + static_cast<std::uint32_t>(u(5) * f.corrupt_bits);
    const std::uint32_t span = static_cast<std::uint32_t>(out.len) * 8U;
    std::uint32_t flipped[8] = {};
    for (std::uint32_t i = 0; i < bits && i < span; ++i) {
      std::uint32_t bit = static_cast<std::uint32_t>(u(6 + i) * span);
      while (std::find(flipped, flipped + i, bit) != flipped + i) bit = (bit + 1) % span;  // distinct bits
      flipped[i] = bit;
      out.data[bit / 8] = static_cast<std::uint8_t>(out.data[bit / 8] ^ (1U << (bit % 8)));
    }
    count(&FaultCounters::corrupted);
    sink.deliver(out, from);
  } else {
    const double delay_s = f.delay_s + f.jitter_s * u(3);
    if (delay_s > 0) {
      count(&FaultCounters::delayed);
      out.t_ns = end_ns + static_cast<std::uint64_t>(delay_s * 1e9 + 0.5);
    }
    if (delay_s > 0 && tick_ >= 0 && out.t_ns >= tick_end_ns) {  // late for its tick
      count(&FaultCounters::late);
      withhold(out, from, end_ns, sink);
      delayed_.push_back({out, from, out.t_ns});
    } else if (delay_s == 0 && u(15) < f.duplicate) {
      count(&FaultCounters::duplicated);
      sink.deliver(out, from);
      sink.deliver(out, from);
    } else if (delay_s == 0 && u(14) < f.reorder && !sync && next_follows && !held_) {
      // Swapped with the next frame (never SYNC, which opens each tick). Whether one is already
      // waiting when this one ends depends on the nodes' threads: the count of swaps varies a
      // little between runs, what the nodes read of a tick does not.
      count(&FaultCounters::reordered);
      held_ = std::make_pair(out, from);
      held = true;
    } else {
      sink.deliver(out, from);
    }
  }
  // Late frames due in the tick this SYNC opens arrive now, marked late: past the deadline of
  // the tick they land in (a lock-stepped node reads them after its tick, as a real one would
  // have computed before they came). Right behind SYNC, so a node always has them before it
  // can have that tick's frames.
  if (sync) {
    for (auto it = delayed_.begin(); it != delayed_.end();) {
      if (it->due_ns < tick_end_ns) {
        WireFrame w = it->w;
        w.flags = static_cast<std::uint8_t>(w.flags | kWireLate);
        w.t_ns = end_ns;
        sink.deliver(w, it->from);
        it = delayed_.erase(it);
      } else {
        ++it;
      }
    }
  }
  return held;
}

}  // namespace boogie::bus
