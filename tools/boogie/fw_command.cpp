#include "fw_command.hpp"

#include <atomic>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "boogie/bus/port.hpp"
#include "boogie/fw/linux_firmware.hpp"
#include "options.hpp"
#include "policy_run.hpp"
#include "stop_signal.hpp"
#include "walk_output.hpp"
#include "walk_telemetry.hpp"

namespace boogie::cli {

namespace {

struct FwOptions {
  ControlOptions control;
  FirmwarePolicyOptions policy;
  BusOptions bus_options;
  double wait_bus_s = 10.0;
  double idle_exit_s = 2.0;
  bool json = false;
  std::string telemetry;  ///< an LCM log file; empty: none
  std::string lcm_live;   ///< a live LCM URL; empty: none
};

const char* end_name(fw::RunEnd e) {
  switch (e) {
    case fw::RunEnd::kStopped: return "stopped by a signal";
    case fw::RunEnd::kBusClosed: return "the simulator closed the bus";
    case fw::RunEnd::kIdle: return "no SYNC for the idle time";
  }
  return "?";
}

void run(const FwOptions& input) {
  FwOptions o = input;
  const FirmwarePolicy policy = firmware_policy(o.policy, o.control);
  ControlChoice control = resolve_control(o.control);
  control.spec.policy = policy.policy;
  const BusChoice buses = resolve_bus(o.bus_options);
  if (!(o.wait_bus_s >= 0.0 && o.wait_bus_s <= 3600.0)) throw std::runtime_error("--wait-bus must be in [0, 3600] s");
  if (!(o.idle_exit_s >= 0.0 && o.idle_exit_s <= 3600.0)) throw std::runtime_error("--idle-exit must be in [0, 3600] s");
  if (const std::string problem = o.lcm_live.empty() ? "" : telemetry::live_url_problem(o.lcm_live); !problem.empty()) {
    throw std::runtime_error("--lcm-live: " + problem);
  }
  std::unique_ptr<telemetry::LcmLogWriter> log;
  std::unique_ptr<telemetry::LcmLive> live;
  std::vector<telemetry::Publisher*> sinks;
  if (!o.telemetry.empty()) sinks.push_back((log = std::make_unique<telemetry::LcmLogWriter>(o.telemetry)).get());
  if (!o.lcm_live.empty()) sinks.push_back((live = std::make_unique<telemetry::LcmLive>(o.lcm_live)).get());
  WalkTelemetry telemetry(sinks, WalkTelemetry::Reward::kFromEnv);
  const double rate_hz = control.spec.control.rate_hz;
  fw::LinuxFirmware::TickHook on_tick;
  if (!sinks.empty()) {
    on_tick = [&](std::uint32_t tick, const core::TickOutput<double>& out, const core::ControlLaw<double>& law) {
      const double t_s = static_cast<double>(tick + 1) / rate_hz;  // the plant's time once this tick's torques have acted
      telemetry.commands(t_s, out);
      telemetry.control(t_s, fw::control_state(law));
    };
  }
  const std::string url = buses.can_url.empty() ? bus::default_can_url() : buses.can_url;
  const std::vector<std::string> urls = bus::bus_urls(url, buses.topology);
  fw::LinuxFirmware firmware(control.spec, core::FirmwareNodeConfig{}, buses.topology, bus::open_ports(urls, buses.topology, o.wait_bus_s));
  if (!o.json) {
    std::fprintf(stderr, "boogie fw: on %s (%zu buses), %s, waiting for the simulator's SYNC\n", url.c_str(), urls.size(),
                 policy.policy ? ("policy " + policy.path).c_str() : "no policy (fixed mu and lags)");
  }
  const std::atomic<bool>& stop = catch_stop_signals();
  const fw::RunEnd end = firmware.run(stop, o.idle_exit_s, on_tick);
  if (log) log->commit();
  const fw::FirmwareReport r = firmware.report();
  if (o.json) {
    std::printf("{\"end\": \"%s\", \"state\": \"%s\", \"ticks\": %u, \"frames_heard\": %u, \"frames_sent\": %llu, \"heartbeats_sent\": %llu, "
                "\"unexpected\": %u, \"rejected\": %u, \"safe_entries\": %u, \"max_abs_controller_torque_Nm\": %.9g, \"feedback_e2e\": %s}\n",
                end == fw::RunEnd::kStopped ? "stopped" : end == fw::RunEnd::kBusClosed ? "bus_closed" : "idle", state_name(r.state),
                r.node.ticks, r.node.frames, static_cast<unsigned long long>(r.frames_sent), static_cast<unsigned long long>(r.heartbeats_sent),
                r.node.unexpected, r.node.rejected, r.node.safe_entries, r.max_abs_controller_torque_Nm, e2e_json(r.node.feedback_e2e).c_str());
    return;
  }
  std::printf("firmware: %u ticks, ended: %s, state %s\n", r.node.ticks, end_name(end), state_name(r.state));
  std::printf("  largest controller torque %.2f N m (before the wire's quantisation)\n", r.max_abs_controller_torque_Nm);
  std::printf("  frames heard %u, sent %llu (%llu heartbeats); unexpected %u, rejected %u; SAFE entries %u; feedback E2E: "
              "%u CRC, %u lost, %u repeated, %u out of sequence, %u stale\n",
              r.node.frames, static_cast<unsigned long long>(r.frames_sent), static_cast<unsigned long long>(r.heartbeats_sent),
              r.node.unexpected, r.node.rejected, r.node.safe_entries, r.node.feedback_e2e.crc_errors, r.node.feedback_e2e.lost,
              r.node.feedback_e2e.repeated, r.node.feedback_e2e.wrong_sequence, r.node.feedback_e2e.stale);
}

}  // namespace

void add_fw_command(CLI::App& app) {
  auto o = std::make_shared<FwOptions>();
  CLI::App* cmd = app.add_subcommand(
      "fw",
      "Run the firmware's Linux port: the same core as the MCU image (CPG, PD, supervisor, E2E, and\n"
      "the exported policy at 20 Hz), talking only CAN. It announces itself with its heartbeat\n"
      "until the simulator (`boogie sim`) starts ticking, then answers every tick's servo feedback\n"
      "with the six leg commands. It ends\n"
      "when the virtual bus closes, when no SYNC has come for --idle-exit seconds, or on SIGINT or\n"
      "SIGTERM, and prints what it heard, sent and rejected.");
  add_bus_options(*cmd, o->bus_options, "default: socketcan:vcan0 where it exists, else virtual:boogie");
  add_controller_options(*cmd, o->control);
  add_gait_options(*cmd, o->control.gait);
  cmd->add_option("--wait-bus", o->wait_bus_s, "how long to wait for a virtual bus to be served (the simulator starting) [s]")
      ->capture_default_str();
  cmd->add_option("--idle-exit", o->idle_exit_s, "end once no SYNC has come for this long after the first [s]; 0: never")
      ->capture_default_str();
  add_firmware_policy_option(*cmd, o->policy);
  cmd->add_flag("--json", o->json, "print the report as one JSON object");
  cmd->add_option("--telemetry", o->telemetry,
                  "write what the firmware knows as an LCM log FILE: per tick its CPG, joint targets and commanded torques, "
                  "and each policy action (the simulator's DIR/telemetry.lcmlog has the robot)");
  cmd->add_option("--lcm-live", o->lcm_live, "also send it live to an LCM URL on this host only: udpm://ADDR:PORT?ttl=0");
  cmd->callback([o] { run(*o); });
}

}  // namespace boogie::cli
