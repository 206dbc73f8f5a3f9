// Feeds: topology files (`--topology FILE.json`) to bus::load_topology_text (what load_topology
// reads a file with), and what it accepts to validate(), worst_case_load() and bus_by_id().
// Finding: a crash, sanitizer report or hang; an exception other than the reader's runtime_error.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "boogie/bus/topology.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace boogie;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  bus::Topology t;
  if (fuzz::refused([&] { t = bus::load_topology_text(text, "fuzz.json"); })) return 0;
  if (fuzz::refused([&] { bus::validate(t); })) return 0;
  for (const bus::BusLoad& l : bus::worst_case_load(t)) {
    if (!(std::isfinite(l.load) && l.load > 0.0)) fuzz::finding("a bus of a valid topology has no finite load");
  }
  const std::vector<std::size_t> by_id = bus::bus_by_id(t);
  for (std::size_t b : by_id) {
    if (b >= t.buses.size()) fuzz::finding("bus_by_id names a bus the topology does not have");
  }
  for (const bus::BusSpec& b : t.buses) {
    for (can::Node n : b.nodes) {
      can::Node back{};
      if (!bus::parse_node(bus::node_name(n), back) || back != n) fuzz::finding("a node's name does not parse back");
    }
  }
  return 0;
}
