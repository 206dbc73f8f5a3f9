#include "log_command.hpp"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "boogie/io/atomic_file.hpp"
#include "options.hpp"
#include "boogie/telemetry/lcm_decode.hpp"
#include "boogie/telemetry/lcm_log.hpp"
#include "boogie/telemetry/lcm_log_reader.hpp"
#include "boogie_lcm/bus_stats_t.hpp"
#include "boogie_lcm/commands_t.hpp"
#include "boogie_lcm/cpg_state_t.hpp"
#include "boogie_lcm/host_command_t.hpp"
#include "boogie_lcm/world_t.hpp"
#include "boogie_lcm/joint_states_t.hpp"
#include "boogie_lcm/policy_action_t.hpp"
#include "boogie_lcm/reward_terms_t.hpp"
#include "boogie_lcm/trunk_state_t.hpp"

namespace boogie::cli {

namespace {

struct LogOptions {
  std::vector<std::string> files;
  std::string out = "out/log";
};

/// One channel's CSV being built: its header, then a row per message.
struct ChannelRows {
  std::string header;
  std::ostringstream rows;
  std::size_t count = 0;
};

std::string columns(const char* name, std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < n; ++i) s += std::string(",") + name + "_" + std::to_string(i);
  return s;
}

template <class T, std::size_t N>
void values(std::ostringstream& o, const T (&v)[N]) {
  for (const T& x : v) o << ',' << +x;
}

/// The row of one message of a known channel (its utime first), or false for an unknown channel.
bool row(const telemetry::LcmLogEvent& e, std::map<std::string, ChannelRows>& tables) {
  const auto decode = [&](auto& m) {
    if (telemetry::decode_checked(m, e.data, e.datalen) < 0) throw std::runtime_error("a message on " + e.channel + " does not decode");
  };
  const char* const known[] = {telemetry::kTrunkChannel, telemetry::kJointsChannel, telemetry::kCommandsChannel, telemetry::kCpgChannel,
                               telemetry::kPolicyChannel, telemetry::kRewardChannel, telemetry::kBusChannel, telemetry::kHostChannel,
                               telemetry::kWorldChannel};
  if (std::none_of(std::begin(known), std::end(known), [&](const char* c) { return e.channel == c; })) return false;
  ChannelRows& t = tables[e.channel];
  std::ostringstream& o = t.rows;
  if (t.count == 0) o.precision(9);
  if (e.channel == telemetry::kTrunkChannel) {
    boogie_lcm::trunk_state_t m{};
    decode(m);
    if (t.header.empty()) t.header = "utime_us,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad" + columns("contact", 6);
    o << m.utime;
    values(o, m.position_m);
    values(o, m.rpy_rad);
    values(o, m.contact);
  } else if (e.channel == telemetry::kJointsChannel) {
    boogie_lcm::joint_states_t m{};
    decode(m);
    if (t.header.empty()) t.header = "utime_us" + columns("q_rad", 18) + columns("q_ref_rad", 18);
    o << m.utime;
    values(o, m.q_rad);
    values(o, m.q_ref_rad);
  } else if (e.channel == telemetry::kCommandsChannel) {
    boogie_lcm::commands_t m{};
    decode(m);
    if (t.header.empty()) t.header = "utime_us" + columns("tau_Nm", 18);
    o << m.utime;
    values(o, m.tau_Nm);
  } else if (e.channel == telemetry::kCpgChannel) {
    boogie_lcm::cpg_state_t m{};
    decode(m);
    if (t.header.empty()) t.header = "utime_us" + columns("x", 18) + columns("y", 18) + ",mu" + columns("theta_hk_rad", 6) + ",duty_factor";
    o << m.utime;
    values(o, m.x);
    values(o, m.y);
    o << ',' << m.mu;
    values(o, m.theta_hk_rad);
    o << ',' << m.duty_factor;
  } else if (e.channel == telemetry::kPolicyChannel) {
    boogie_lcm::policy_action_t m{};
    decode(m);
    if (t.header.empty()) t.header = "utime_us,n,action...,mu" + columns("theta_hk_rad", 6);
    o << m.utime << ',' << m.n;
    for (double a : m.action) o << ',' << a;
    o << ',' << m.mu;
    values(o, m.theta_hk_rad);
  } else if (e.channel == telemetry::kRewardChannel) {
    boogie_lcm::reward_terms_t m{};
    decode(m);
    if (t.header.empty()) t.header = "utime_us,forward,alive,lateral,height,pitch,thesis_reward,shaping,reward";
    o << m.utime << ',' << m.forward << ',' << m.alive << ',' << m.lateral << ',' << m.height << ',' << m.pitch << ','
      << m.thesis_reward << ',' << m.shaping << ',' << m.reward;
  } else if (e.channel == telemetry::kBusChannel) {
    boogie_lcm::bus_stats_t m{};
    decode(m);
    if (t.header.empty()) t.header = "utime_us,bus,frames,load,crc_errors,lost,deadline_misses";
    o << m.utime << ',' << m.bus << ',' << m.frames << ',' << m.load << ',' << m.crc_errors << ',' << m.lost << ',' << m.deadline_misses;
  } else if (e.channel == telemetry::kHostChannel) {
    boogie_lcm::host_command_t m{};
    decode(m);
    if (t.header.empty()) t.header = "utime_us,action,gait,vx_mps,wz_rad_s,mode,held_vx_mps,held_wz_rad_s,seeking,waypoint_x_m,waypoint_y_m";
    o << m.utime << ',' << m.action << ',' << m.gait << ',' << m.vx_mps << ',' << m.wz_rad_s << ',' << m.mode << ',' << m.held_vx_mps << ','
      << m.held_wz_rad_s << ',' << +m.seeking;
    values(o, m.waypoint_m);
  } else if (e.channel == telemetry::kWorldChannel) {
    boogie_lcm::world_t m{};
    decode(m);
    if (t.header.empty()) t.header = "utime_us,terrain,terrain_seed,gravity_mps2";
    o << m.utime << ',' << m.terrain << ',' << m.terrain_seed << ',' << m.gravity_mps2;
  }
  o << '\n';
  ++t.count;
  return true;
}

bool is_lcm_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[4] = {};
  in.read(reinterpret_cast<char*>(magic), 4);
  return in.gcount() == 4 && magic[0] == 0xED && magic[1] == 0xA1 && magic[2] == 0xDA && magic[3] == 0x01;  // LCM's event sync word
}

void write_table(const std::filesystem::path& path, const std::string& header, const std::string& rows) {
  io::AtomicFile f(path);
  f.write(header + "\n" + rows);
  f.commit();
}

}  // namespace

std::map<std::string, CsvTable> lcm_log_tables(const std::string& path, std::size_t& unknown) {
  return lcm_log_tables_from_bytes(telemetry::read_log_file(path), path, unknown);
}

std::map<std::string, CsvTable> lcm_log_tables_from_bytes(std::string_view log, const std::string& path, std::size_t& unknown) {
  telemetry::LcmLogReader reader(log);
  std::map<std::string, ChannelRows> tables;
  unknown = 0;
  for (const telemetry::LcmLogEvent* e = reader.next(); e != nullptr; e = reader.next()) unknown += row(*e, tables) ? 0U : 1U;
  if (tables.empty()) throw std::runtime_error("'" + path + "' holds no Boogie telemetry");
  std::map<std::string, CsvTable> csv;
  for (const auto& [channel, t] : tables) csv[channel] = {t.header, t.rows.str(), t.count};
  return csv;
}

/// A candump log line "(SECONDS) IFACE ID#DATA" (classic) or "ID##F DATA" (FD, F its flags).
std::string candump_rows(std::istream& in, const std::string& path, std::size_t& n) {
  std::ostringstream rows;
  std::string line;
  std::size_t line_no = 0;
  n = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string stamp, iface, frame;
    if (!(fields >> stamp >> iface >> frame) || stamp.size() < 3 || stamp.front() != '(' || stamp.back() != ')') {
      throw std::runtime_error("'" + path + "' line " + std::to_string(line_no) + " is not a candump log line: " + line);
    }
    const std::size_t hash = frame.find('#');
    if (hash == std::string::npos || hash == 0) {
      throw std::runtime_error("'" + path + "' line " + std::to_string(line_no) + " has no ID#DATA: " + line);
    }
    const bool fd = frame.size() > hash + 1 && frame[hash + 1] == '#';
    // "ID##" without its flags digit: substr past the end would throw std::out_of_range.
    if (fd && frame.size() < hash + 3) {
      throw std::runtime_error("'" + path + "' line " + std::to_string(line_no) + " has no ID#DATA: " + line);
    }
    const std::string data = frame.substr(hash + (fd ? 3 : 1));
    rows << stamp.substr(1, stamp.size() - 2) << ',' << iface << ',' << frame.substr(0, hash) << ',' << (fd ? 1 : 0) << ','
         << data.size() / 2 << ',' << data << '\n';
    ++n;
  }
  return rows.str();
}

namespace {

void convert_lcm(const std::string& path, const std::filesystem::path& out) {
  std::size_t unknown = 0;
  for (const auto& [channel, t] : lcm_log_tables(path, unknown)) {
    write_table(out / (channel + ".csv"), t.header, t.rows);
    std::printf("  %s: %zu messages -> %s\n", channel.c_str(), t.count, (out / (channel + ".csv")).string().c_str());
  }
  if (unknown > 0) std::printf("  (%zu messages on other channels skipped)\n", unknown);
}

void convert_candump(const std::string& path, const std::filesystem::path& out) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::size_t n = 0;
  const std::string rows = candump_rows(in, path, n);
  const std::filesystem::path csv = out / (std::filesystem::path(path).stem().string() + ".csv");
  write_table(csv, "time_s,interface,id_hex,fd,length,data_hex", rows);
  std::printf("  %zu frames -> %s\n", n, csv.string().c_str());
}

void run(const LogOptions& o) {
  for (const std::string& f : o.files) {
    if (!std::filesystem::is_regular_file(f)) throw std::runtime_error("no such log file '" + f + "'");
  }
  const std::filesystem::path out = prepare_out(o.out);
  for (const std::string& f : o.files) {
    std::printf("%s\n", f.c_str());
    if (is_lcm_log(f)) {
      convert_lcm(f, out);
    } else {
      convert_candump(f, out);
    }
  }
}

}  // namespace

void add_log_command(CLI::App& app) {
  auto o = std::make_shared<LogOptions>();
  CLI::App* cmd = app.add_subcommand(
      "log",
      "Convert logs to CSV: an LCM log (a run's telemetry.lcmlog) to one CSV per channel\n"
      "(BOOGIE_TRUNK.csv, BOOGIE_JOINTS.csv, ...; a column per field, units in the names), a candump\n"
      "log (a run's can0.log, ...) to NAME.csv with time, interface, id, FD flag, length and data.\n"
      "The format is recognised from the file.");
  cmd->add_option("files", o->files, "LCM or candump log files")->required();
  cmd->add_option("--out", o->out, "output directory DIR (created if missing)")->capture_default_str();
  cmd->callback([o] { run(*o); });
}

}  // namespace boogie::cli
