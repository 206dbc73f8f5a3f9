#include "busload_command.hpp"

#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "boogie/bus/topology.hpp"

namespace boogie::cli {

namespace {

struct BusloadOptions {
  std::string topology = "default";
  double max_load_percent = 70.0;
  bool json = false;
  bool detail = false;
};

const char* kind_name(can::Kind k) {
  switch (k) {
    case can::Kind::kEStop: return "e-stop";
    case can::Kind::kSync: return "sync";
    case can::Kind::kLegCommand: return "leg torque command";
    case can::Kind::kHostMode: return "host mode";
    case can::Kind::kHostMotion: return "host motion";
    case can::Kind::kServoFeedback: return "servo feedback";
    case can::Kind::kFoot: return "foot sensor";
    case can::Kind::kImuAttitude: return "imu attitude";
    case can::Kind::kImuRate: return "imu rate";
    case can::Kind::kImuAccel: return "imu acceleration";
    case can::Kind::kHeartbeat: return "heartbeat";
  }
  return "?";
}

std::string bus_label(const bus::BusSpec& b) {
  char s[96];
  if (b.kind == bus::BusKind::kClassic) {
    std::snprintf(s, sizeof s, "classic CAN %g Mbit/s", b.nominal_bps / 1e6);
  } else {
    std::snprintf(s, sizeof s, "CAN FD %g/%g Mbit/s", b.nominal_bps / 1e6, b.data_bps / 1e6);
  }
  return s;
}

int run(const BusloadOptions& o) {
  if (!(o.max_load_percent > 0.0 && o.max_load_percent <= 100.0)) {
    throw std::runtime_error("--max-load must be in (0, 100], got " + std::to_string(o.max_load_percent));
  }
  const bus::Topology t = bus::load_topology(o.topology);
  const std::vector<bus::BusLoad> loads = bus::worst_case_load(t);
  bool over = false;
  if (o.json) {
    std::printf("{\"rate_hz\": %.17g, \"buses\": [", t.rate_hz);
    for (std::size_t i = 0; i < loads.size(); ++i) {
      const bus::BusLoad& l = loads[i];
      std::printf("%s{\"name\": \"%s\", \"kind\": \"%s\", \"nominal_bps\": %.17g, \"data_bps\": %.17g, \"frames_per_s\": %.17g, "
                  "\"worst_case_load\": %.17g}",
                  i ? ", " : "", l.bus.name.c_str(), l.bus.kind == bus::BusKind::kFd ? "fd" : "classic", l.bus.nominal_bps,
                  l.bus.data_bps, l.frames_per_s, l.load);
      over = over || 100.0 * l.load > o.max_load_percent;
    }
    std::printf("]}\n");
  } else {
    std::printf("worst-case bus load at %g Hz (topology: %s)\n", t.rate_hz, o.topology.c_str());
    for (const bus::BusLoad& l : loads) {
      std::string nodes;
      for (can::Node n : l.bus.nodes) {
        nodes.append(" ");
        nodes.append(bus::node_name(n));
      }
      const bool bus_over = 100.0 * l.load > o.max_load_percent;
      over = over || bus_over;
      std::printf("  %-8s %-22s %7.0f frames/s  %5.1f%%%s   nodes: fw sim%s\n", l.bus.name.c_str(), bus_label(l.bus).c_str(),
                  l.frames_per_s, 100.0 * l.load, bus_over ? " OVER" : "", nodes.c_str());
      if (o.detail) {
        std::map<std::string, std::pair<double, double>> by_kind;  // frames/s, busy s/s
        for (const bus::MessageLoad& m : l.messages) {
          auto& k = by_kind[kind_name(m.message->kind)];
          k.first += m.frames_per_s;
          k.second += m.frames_per_s * m.frame_s;
        }
        for (const auto& [name, v] : by_kind) {
          std::printf("      %-20s %7.0f frames/s  %5.1f%%\n", name.c_str(), v.first, 100.0 * v.second);
        }
      }
    }
    std::printf("limit %.0f%%: %s\n", o.max_load_percent, over ? "exceeded" : "every bus within it");
  }
  return over ? 3 : 0;
}

}  // namespace

void add_busload_command(CLI::App& app) {
  auto o = std::make_shared<BusloadOptions>();
  CLI::App* cmd = app.add_subcommand(
      "busload",
      "Worst-case load of every CAN bus, from the protocol's message table and a topology: each\n"
      "frame at its exact worst-case length (classic: 47 + 8n bits + stuff; FD: both bit rates).\n"
      "Exits 3 when a bus is above --max-load.");
  cmd->add_option("--topology", o->topology,
                  "default (3 CAN FD buses, 1/5 Mbit/s), classic-per-leg (6 classic buses), or a JSON file "
                  "(docs/ARCHITECTURE.md, \"CAN\")")
      ->capture_default_str();
  cmd->add_option("--max-load", o->max_load_percent, "highest acceptable worst-case load [%]")->capture_default_str();
  cmd->add_flag("--json", o->json, "print the loads as JSON");
  cmd->add_flag("--detail", o->detail, "break each bus down by message kind");
  cmd->callback([o] {
    const int code = run(*o);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace boogie::cli
