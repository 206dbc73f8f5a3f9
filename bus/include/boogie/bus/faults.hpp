// Faults a virtual bus injects into what it carries (issue 8's campaign), and the decisions it
// takes frame by frame.
//
// Every decision is a hash of the plan's seed and where the frame is — its bus, its id, the tick
// of the bus's last SYNC and its place among that tick's frames of its id — not a draw from a
// running generator: the same plan hits the same frames however the nodes' threads interleave
// (the firmware's start-up heartbeats, whose count follows the wall clock, shift nothing).
//
// Faults run on the lock-step bus (virtual time). There a frame that does not arrive when it
// is due is replaced by a *withheld notice* to every node that would have heard it: the id and
// no data. A node's protocol logic never reads it (E2E and the supervisor see exactly what a real
// node sees: nothing); it only tells the lock-step loop that this tick's frame is not coming,
// standing in for the wall-clock time a real node would wait before giving up on it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace boogie::bus {

/// A fault that lasts a window of bus time on one bus (or, for a servo node, one leg).
struct FaultWindow {
  std::size_t target = 0;  ///< the bus index (bus-off, babble) or the leg (servo stop)
  double from_s = 0.0;     ///< start [s of bus time; tick k starts at k / rate]
  double for_s = 0.0;      ///< duration [s]
  bool covers(double t_s) const { return t_s >= from_s && t_s < from_s + for_s; }
};

struct FaultPlan {
  std::uint64_t seed = 1;
  double loss = 0.0;             ///< probability that a frame is lost, each frame alike [0, 1]
  double burst = 0.0;            ///< probability that a burst of losses starts at a frame [0, 1]
  std::uint32_t burst_frames = 8;  ///< frames a burst loses on its bus, in a row [1, 1000]
  double delay_s = 0.0;          ///< every frame's delivery is late by this [s, 0..1]
  double jitter_s = 0.0;         ///< ... plus a uniform [0, jitter) [s, 0..1]
  double duplicate = 0.0;        ///< probability that a frame is delivered twice [0, 1]
  double reorder = 0.0;          ///< probability that a frame swaps places with the next [0, 1]
  double corrupt = 0.0;          ///< probability that a frame's payload is corrupted after its CRC [0, 1]
  std::uint32_t corrupt_bits = 2;  ///< bits a corruption flips: 1..corrupt_bits, in bytes 0..len-1 [1, 8]
  std::vector<FaultWindow> bus_off;     ///< the bus carries nothing
  std::vector<FaultWindow> babble;      ///< a babbling node floods id 0x000: nothing else gets through
  std::vector<FaultWindow> servo_stop;  ///< a leg's servo node is off, then restarts

  bool any() const {
    return loss > 0 || burst > 0 || delay_s > 0 || jitter_s > 0 || duplicate > 0 || reorder > 0 || corrupt > 0 ||
           !bus_off.empty() || !babble.empty() || !servo_stop.empty();
  }
};

/// One of `windows` on `target` covers bus time `t_s`.
bool any_covers(const std::vector<FaultWindow>& windows, std::size_t target, double t_s);

/// What a bus's fault injection did.
struct FaultCounters {
  std::uint64_t lost = 0;        ///< random losses and bursts
  std::uint64_t off = 0;         ///< frames a bus-off window swallowed
  std::uint64_t starved = 0;     ///< frames a babbler kept off the bus
  std::uint64_t silenced = 0;    ///< frames of a stopped servo node
  std::uint64_t delayed = 0;     ///< delivered late (after the tick they were due in: `late`)
  std::uint64_t late = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t corrupted = 0;   ///< deliveries with a corrupted payload
  std::uint64_t babble_frames = 0;
  std::uint64_t notices = 0;     ///< withheld notices sent (one per frame withheld)

  FaultCounters& operator+=(const FaultCounters& o);
  bool operator==(const FaultCounters&) const = default;
};

/// Parses a plan from "key=value,..." (`boogie walk --faults`): seed, loss, burst, burst-frames,
/// delay, jitter (ms), duplicate, reorder, corrupt, corrupt-bits, and the windows
/// bus-off=BUS@FROM+FOR, babble=BUS@FROM+FOR (bus by index or name), servo-stop=LEG@FROM+FOR
/// (leg 0-5), times in seconds; a window key may repeat. `bus_names` names the topology's buses.
/// Throws std::invalid_argument naming the key and what is wrong.
FaultPlan parse_faults(const std::string& text, const std::vector<std::string>& bus_names);

/// The one-line form of a plan ("loss=0.05,seed=1"), as parse_faults reads it.
std::string to_string(const FaultPlan& plan, const std::vector<std::string>& bus_names);

/// A uniform number in [0, 1) from the seed and a frame's coordinates (SplitMix64 of their mix).
double fault_uniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t salt);

}  // namespace boogie::bus
