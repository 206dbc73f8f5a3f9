#include "walk_output.hpp"

#include <cstdio>

#include "cpg_trace.hpp"

namespace boogie::cli {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

std::string e2e_json(const can::E2eCounters& c) {
  return "{\"crc_errors\": " + std::to_string(c.crc_errors) + ", \"repeated\": " + std::to_string(c.repeated) + ", \"lost\": " +
         std::to_string(c.lost) + ", \"wrong_sequence\": " + std::to_string(c.wrong_sequence) + ", \"stale\": " + std::to_string(c.stale) + "}";
}

std::string faults_json(const bus::FaultCounters& c) {
  std::string j;
  const auto add = [&](const char* name, std::uint64_t v) { j += (j.empty() ? "{\"" : ", \"") + std::string(name) + "\": " + std::to_string(v); };
  add("lost", c.lost);
  add("off", c.off);
  add("starved", c.starved);
  add("silenced", c.silenced);
  add("delayed", c.delayed);
  add("late", c.late);
  add("duplicated", c.duplicated);
  add("reordered", c.reordered);
  add("corrupted", c.corrupted);
  add("babble_frames", c.babble_frames);
  add("notices", c.notices);
  return j + "}";
}

const char* state_name(core::FirmwareState s) {
  switch (s) {
    case core::FirmwareState::kOperational: return "operational";
    case core::FirmwareState::kSafe: return "safe";
    case core::FirmwareState::kEStopped: return "e-stopped";
  }
  return "?";
}

std::string bus_json(const walk::BusReport& b) {
  std::string buses;
  for (const auto& x : b.buses) {
    std::string ids;
    for (const auto& [id, n] : x.frames_by_id) {
      char key[16];
      std::snprintf(key, sizeof key, "\"0x%03X\": ", id);
      ids += (ids.empty() ? "" : ", ") + std::string(key) + std::to_string(n);
    }
    buses += (buses.empty() ? "" : ", ") + std::string("{\"name\": \"") + x.name + "\", \"frames\": " + std::to_string(x.frames) +
             ", \"logged\": " + std::to_string(x.logged) + ", \"load\": " + num(x.load) + ", \"frames_by_id\": {" + ids +
             "}, \"faults\": " + faults_json(x.faults) + "}";
  }
  std::string states = "null";
  if (b.firmware) {
    states = "[";
    for (const auto& c : b.firmware->state_changes) {
      states += (states.size() > 1 ? ", " : "") + std::string("[") + std::to_string(c.tick) + ", \"" + state_name(c.state) + "\"]";
    }
    states += "]";
  }
  // The firmware's own counters are known when it ran here (a thread); a firmware process
  // (`boogie fw`) prints its own, and these are null.
  const std::optional<fw::FirmwareReport>& f = b.firmware;
  const auto fw_count = [&](auto get) { return f ? std::to_string(get(*f)) : std::string("null"); };
  return "{\"path\": \"" + b.path + "\", \"proxy\": " + (b.proxy ? "true" : "false") + ", \"mode\": \"" + (b.real_time ? "real-time" : "lock-step") + "\", \"firmware\": \"" +
         (!f ? "process" : b.path == "local" ? "walk's thread" : "thread") + "\", \"frames_from_plant\": " + std::to_string(b.frames_sent_by_plant) +
         ", \"frames_to_plant\": " + std::to_string(b.frames_received_by_plant) + ", \"frames_from_firmware\": " +
         fw_count([](const fw::FirmwareReport& r) { return r.frames_sent; }) + ", \"frames_to_firmware\": " +
         fw_count([](const fw::FirmwareReport& r) { return r.node.frames; }) + ", \"e2e_faults\": {\"feedback_at_firmware\": " +
         (f ? e2e_json(f->node.feedback_e2e) : std::string("null")) + ", \"commands_at_servos\": " + e2e_json(b.command_e2e) +
         "}, \"unexpected_frames\": {\"firmware\": " + fw_count([](const fw::FirmwareReport& r) { return r.node.unexpected; }) +
         ", \"plant\": " + std::to_string(b.plant_unexpected) + "}, \"rejected_frames\": {\"firmware\": " +
         fw_count([](const fw::FirmwareReport& r) { return r.node.rejected; }) + ", \"plant\": " + std::to_string(b.plant_rejected) +
         "}, \"e2e_crc_errors\": {\"firmware\": " + fw_count([](const fw::FirmwareReport& r) { return r.node.e2e.crc_errors; }) +
         ", \"plant\": " + std::to_string(b.plant_e2e.crc_errors) + "}, \"safe_entries\": " +
         fw_count([](const fw::FirmwareReport& r) { return r.node.safe_entries; }) + ", \"firmware_states\": " + states +
         ", \"servo_timeout_leg_ticks\": " + std::to_string(b.servo_timeout_leg_ticks) + ", \"deadline_misses\": " +
         std::to_string(b.deadline_misses) + ", \"plant_overruns\": " + std::to_string(b.plant_overruns) + ", \"buses\": [" + buses + "], \"latency_s\": " +
         (b.latency_p99_s ? "{\"p50\": " + num(*b.latency_p50_s) + ", \"p99\": " + num(*b.latency_p99_s) + ", \"max\": " + num(*b.latency_max_s) + "}" : std::string("null")) + "}";
}

namespace {

std::string opt(const std::optional<double>& v) { return v ? num(*v) : "null"; }

std::string tracking_json(const std::vector<walk::CommandTracking>& segments) {
  std::string j = "[";
  for (const walk::CommandTracking& t : segments) {
    j += (j.size() > 1 ? ", " : "") + std::string("{\"t_start_s\": ") + num(t.t_start_s) + ", \"t_end_s\": " + num(t.t_end_s) +
         ", \"mode\": \"" + t.mode + "\", \"vx_command_mps\": " + num(t.vx_command_mps) + ", \"wz_command_radps\": " +
         num(t.wz_command_rad_s) + ", \"cycles\": " + std::to_string(t.cycles) + ", \"vx_mean_mps\": " + opt(t.vx_mean_mps) +
         ", \"wz_mean_radps\": " + opt(t.wz_mean_rad_s) + ", \"vx_rms_error_mps\": " + opt(t.vx_rms_error_mps) +
         ", \"wz_rms_error_radps\": " + opt(t.wz_rms_error_rad_s) + "}";
  }
  return j + "]";
}

std::string mission_json(const walk::MissionReport& m) {
  std::string points = "[";
  for (const auto& [x, y] : m.waypoints) points += (points.size() > 1 ? ", " : "") + std::string("[") + num(x) + ", " + num(y) + "]";
  return "{\"waypoints\": " + points + "], \"reached\": " + std::to_string(m.reached) + ", \"all_reached\": " +
         (m.all_reached ? "true" : "false") + ", \"path_error_rms_m\": " + num(m.path_error_rms_m) + ", \"path_error_max_m\": " +
         num(m.path_error_max_m) + ", \"end_error_m\": " + num(m.end_error_m) + "}";
}

}  // namespace

std::string summary_json(const walk::WalkSummary& s, bool with_timing) {
  std::string j = "{\n";
  const auto field = [&](const char* name, const std::string& value, bool last = false) {
    j += "  \"";
    j += name;
    j += "\": ";
    j += value;
    j += last ? "\n" : ",\n";
  };
  field("physics", "\"" + s.physics + "\"");
  field("terrain", "{\"spec\": \"" + s.terrain + "\", \"seed\": " + std::to_string(s.terrain_seed) + "}");
  field("reflex", "\"" + s.reflex + "\"");
  field("distance_m", num(s.distance_m));
  field("max_distance_from_start_m", num(s.max_distance_from_start_m));
  field("mean_forward_velocity_mps", num(s.mean_forward_velocity_mps));
  field("lateral_drift_m", num(s.lateral_drift_m));
  field("heading_change_rad", num(s.heading_change_rad));
  field("cg_height_min_m", num(s.cg_height_min_m));
  field("cg_height_max_m", num(s.cg_height_max_m));
  field("max_abs_roll_rad", num(s.max_abs_roll_rad));
  field("max_abs_pitch_rad", num(s.max_abs_pitch_rad));
  std::string duty = "[";
  for (std::size_t leg = 0; leg < s.duty_factor.size(); ++leg) duty += (leg ? ", " : "") + num(s.duty_factor[leg]);
  field("duty_factor", duty + "]");
  field("stance_legs_min", std::to_string(s.stance_legs_min));
  field("stance_3plus_fraction", num(s.stance_3plus_fraction));
  std::string touchdowns = "[";
  for (std::size_t leg = 0; leg < s.touchdowns.size(); ++leg) touchdowns += (leg ? ", " : "") + std::to_string(s.touchdowns[leg]);
  field("touchdowns", touchdowns + "]");
  std::string chatter = "[";
  for (std::size_t leg = 0; leg < s.contact_chatter.size(); ++leg) chatter += (leg ? ", " : "") + std::to_string(s.contact_chatter[leg]);
  field("contact_chatter", chatter + "]");
  std::string per_cycle = "[";
  for (std::size_t leg = 0; leg < s.touchdowns_per_cycle.size(); ++leg) per_cycle += (leg ? ", " : "") + num(s.touchdowns_per_cycle[leg]);
  field("touchdowns_per_cycle", per_cycle + "]");
  field("gait_cycles", num(s.gait_cycles));
  field("max_abs_torque_Nm", num(s.max_abs_torque_Nm));
  field("max_abs_controller_torque_Nm", s.max_abs_controller_torque_Nm ? num(*s.max_abs_controller_torque_Nm) : "null");
  field("max_abs_command_torque_Nm", num(s.max_abs_command_torque_Nm));
  field("fell", s.fell ? "true" : "false");
  field("done_reason", s.done_reason ? "\"" + *s.done_reason + "\"" : "null");
  field("joint_rate_rms_rad_s", num(s.joint_rate_rms_rad_s));
  field("mechanical_energy_J", num(s.mechanical_energy_J));
  field("mean_mechanical_power_W", num(s.mean_mechanical_power_W));
  field("cost_of_transport", opt(s.cost_of_transport));
  field("max_penetration_m", num(s.max_penetration_m));
  field("leg_contact_s", num(s.leg_contact_s));
  field("command_tracking", tracking_json(s.command_tracking));
  field("mission", s.mission ? mission_json(*s.mission) : "null");
  field("bus", s.bus ? bus_json(*s.bus) : "null");
  field("sim_time_s", num(s.sim_time_s));
  field("wall_time_s", with_timing ? num(s.wall_time_s) : "null");
  field("real_time_factor", with_timing ? num(s.real_time_factor) : "null", true);
  return j + "}\n";
}

std::string summary_text(const walk::WalkSummary& s) {
  char buf[1024];
  char controller[48] = "";
  if (s.max_abs_controller_torque_Nm) std::snprintf(controller, sizeof controller, "%.2f N m from the controller,", *s.max_abs_controller_torque_Nm);
  std::string duty;
  std::string steps;
  for (std::size_t leg = 0; leg < s.duty_factor.size(); ++leg) {
    char b[32];
    std::snprintf(b, sizeof b, " %.2f", s.duty_factor[leg]);
    duty += b;
    std::snprintf(b, sizeof b, " %.2f (%d)", s.touchdowns_per_cycle[leg], s.contact_chatter[leg]);
    steps += b;
  }
  std::snprintf(buf, sizeof buf,
                "  walked %.3f m in %.2f s: forward %.3f m/s, lateral drift %+.3f m, heading change %+.1f deg\n"
                "  CG height %.4f .. %.4f m; max |roll| %.1f deg, max |pitch| %.1f deg\n"
                "  duty factor per leg (from foot contacts):%s; fewest feet down %d, 3 or more %.1f%% of the time\n"
                "  touchdowns per CPG cycle per leg (contact chatter in stance):%s\n"
                "  largest torque: %s %.2f N m in the command frames, %.2f N m applied; %s%s\n"
                "  %.1fx real time (%.2f s wall)\n",
                s.distance_m, s.sim_time_s, s.mean_forward_velocity_mps, s.lateral_drift_m, s.heading_change_rad * 57.2957795,
                s.cg_height_min_m, s.cg_height_max_m, s.max_abs_roll_rad * 57.2957795, s.max_abs_pitch_rad * 57.2957795,
                duty.c_str(), s.stance_legs_min, 100.0 * s.stance_3plus_fraction, steps.c_str(), controller, s.max_abs_command_torque_Nm, s.max_abs_torque_Nm, s.fell ? "FELL" : "no fall",
                s.done_reason ? (" (stopped: " + *s.done_reason + ")").c_str() : "", s.real_time_factor, s.wall_time_s);
  std::string out = buf;
  if (s.leg_contact_s > 0.0) {
    std::snprintf(buf, sizeof buf, "  stumbles: a coxa, femur or tibia touched the ground for %.3f s\n", s.leg_contact_s);
    out += buf;
  }
  if (s.cost_of_transport) {
    std::snprintf(buf, sizeof buf, "  mechanical power at the joints %.2f W on average (%.1f J); cost of transport %.3f\n", s.mean_mechanical_power_W,
                  s.mechanical_energy_J, *s.cost_of_transport);
  } else {
    std::snprintf(buf, sizeof buf, "  mechanical power at the joints %.2f W on average (%.1f J); no cost of transport (under %.2f m/s)\n",
                  s.mean_mechanical_power_W, s.mechanical_energy_J, walk::kMinTransportSpeed_mps);
  }
  out += buf;
  for (const walk::CommandTracking& t : s.command_tracking) {
    if (t.vx_rms_error_mps) {
      std::snprintf(buf, sizeof buf, "  command %.1f-%.1f s %s vx %+.3f m/s wz %+.3f rad/s: measured %+.3f m/s %+.3f rad/s over %d cycles, RMS error %.3f m/s %.3f rad/s\n",
                    t.t_start_s, t.t_end_s, t.mode.c_str(), t.vx_command_mps, t.wz_command_rad_s, *t.vx_mean_mps, *t.wz_mean_rad_s, t.cycles,
                    *t.vx_rms_error_mps, *t.wz_rms_error_rad_s);
    } else {
      std::snprintf(buf, sizeof buf, "  command %.1f-%.1f s %s vx %+.3f m/s wz %+.3f rad/s: no whole cycle after %.0f s of settling\n", t.t_start_s,
                    t.t_end_s, t.mode.c_str(), t.vx_command_mps, t.wz_command_rad_s, walk::kTrackingSettle_s);
    }
    out += buf;
  }
  if (s.mission) {
    const walk::MissionReport& m = *s.mission;
    std::snprintf(buf, sizeof buf, "  mission: %zu of %zu waypoints reached%s; path error RMS %.3f m, max %.3f m; %.3f m from the last waypoint at the end\n",
                  m.reached, m.waypoints.size(), m.all_reached ? " (all)" : "", m.path_error_rms_m, m.path_error_max_m, m.end_error_m);
    out += buf;
  }
  if (s.bus) {
    const walk::BusReport& b = *s.bus;
    std::string loads;
    for (const auto& x : b.buses) {
      char l[48];
      std::snprintf(l, sizeof l, "%s%s %.1f%%", loads.empty() ? "" : ", ", x.name.c_str(), 100.0 * x.load);
      loads += l;
    }
    const auto faults = [](const can::E2eCounters& c) { return c.crc_errors + c.repeated + c.wrong_sequence; };
    const std::string firmware_side =
        b.firmware ? "E2E faults " + std::to_string(faults(b.firmware->node.feedback_e2e) + faults(b.command_e2e)) + ", SAFE entries " +
                         std::to_string(b.firmware->node.safe_entries)
                   : "E2E faults at the servos " + std::to_string(faults(b.command_e2e)) + " (the firmware process reports its own)";
    std::snprintf(buf, sizeof buf, "  bus (%s%s, %s): %llu frames; measured load %s; %s, servo timeouts %u\n", b.path.c_str(),
                  b.proxy ? ", the firmware behind a proxy" : "",
                  b.real_time ? "real time" : "lock-step",
                  static_cast<unsigned long long>(b.frames_sent_by_plant + b.frames_received_by_plant),
                  loads.empty() ? "not measured" : loads.c_str(), firmware_side.c_str(), b.servo_timeout_leg_ticks);
    out += buf;
    bus::FaultCounters injected{};
    for (const auto& x : b.buses) injected += x.faults;
    if (injected.notices + injected.corrupted + injected.duplicated + injected.reordered + injected.delayed > 0) {
      std::snprintf(buf, sizeof buf,
                    "  faults injected: %llu lost, %llu off, %llu starved by a babbler, %llu of stopped servos, %llu late, %llu duplicated, "
                    "%llu reordered, %llu corrupted; CRC errors caught %s at the firmware, %u at the servos\n",
                    static_cast<unsigned long long>(injected.lost), static_cast<unsigned long long>(injected.off),
                    static_cast<unsigned long long>(injected.starved), static_cast<unsigned long long>(injected.silenced),
                    static_cast<unsigned long long>(injected.late), static_cast<unsigned long long>(injected.duplicated),
                    static_cast<unsigned long long>(injected.reordered), static_cast<unsigned long long>(injected.corrupted),
                    b.firmware ? std::to_string(b.firmware->node.e2e.crc_errors).c_str() : "(its own report)", b.plant_e2e.crc_errors);
      out += buf;
    }
    if (b.latency_p99_s) {
      std::snprintf(buf, sizeof buf, "  command latency p50 %.0f us, p99 %.0f us, max %.0f us; deadline misses %u, plant overruns %u\n",
                    *b.latency_p50_s * 1e6, *b.latency_p99_s * 1e6, *b.latency_max_s * 1e6, b.deadline_misses, b.plant_overruns);
      out += buf;
    }
  }
  return out;
}

std::string trace_csv(const walk::WalkResult& r) {
  std::string out = "t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad";
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) out += ",q_" + joint_name(i) + "_rad";
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) out += ",q_ref_" + joint_name(i) + "_rad";
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) out += ",tau_" + joint_name(i) + "_Nm";
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) out += ",contact_L" + std::to_string(leg + 1);
  out += '\n';
  char buf[40];
  for (const walk::WalkSample& s : r.trace) {
    std::snprintf(buf, sizeof buf, "%.4f", s.t_s);
    out += buf;
    for (double v : s.position_m) {
      std::snprintf(buf, sizeof buf, ",%.6f", v);
      out += buf;
    }
    for (double v : s.rpy_rad) {
      std::snprintf(buf, sizeof buf, ",%.6f", v);
      out += buf;
    }
    for (const auto* a : {&s.q_rad, &s.q_ref_rad, &s.tau_Nm}) {
      for (double v : *a) {
        std::snprintf(buf, sizeof buf, ",%.6g", v);
        out += buf;
      }
    }
    for (bool c : s.contact) out += c ? ",1" : ",0";
    out += '\n';
  }
  return out;
}

}  // namespace boogie::cli
