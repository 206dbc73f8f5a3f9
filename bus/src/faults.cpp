#include "boogie/bus/faults.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <stdexcept>
#include <string_view>

namespace boogie::bus {

bool any_covers(const std::vector<FaultWindow>& windows, std::size_t target, double t_s) {
  return std::any_of(windows.begin(), windows.end(), [&](const FaultWindow& w) { return w.target == target && w.covers(t_s); });
}

FaultCounters& FaultCounters::operator+=(const FaultCounters& o) {
  lost += o.lost;
  off += o.off;
  starved += o.starved;
  silenced += o.silenced;
  delayed += o.delayed;
  late += o.late;
  duplicated += o.duplicated;
  reordered += o.reordered;
  corrupted += o.corrupted;
  babble_frames += o.babble_frames;
  notices += o.notices;
  return *this;
}

double fault_uniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t salt) {
  // SplitMix64's finaliser over a mix of the coordinates: every input bit moves every output bit.
  const auto mix = [](std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  std::uint64_t h = mix(seed + 0x9E3779B97F4A7C15ULL);
  for (const std::uint64_t v : {a, b, c, salt}) h = mix(h ^ (v + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2)));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

namespace {

double number(std::string_view key, std::string_view v, double lo, double hi) {
  double x = 0.0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc{} || end != v.data() + v.size()) throw std::invalid_argument("--faults " + std::string(key) + ": not a number: '" + std::string(v) + "'");
  if (!(x >= lo && x <= hi)) {
    char range[96];
    std::snprintf(range, sizeof range, "must be in [%g, %g], got %g", lo, hi, x);
    throw std::invalid_argument("--faults " + std::string(key) + ": " + range);
  }
  return x;
}

FaultWindow window(std::string_view key, std::string_view v, const std::vector<std::string>& targets, bool legs) {
  const std::size_t at = v.find('@');
  const std::size_t plus = v.find('+', at == std::string_view::npos ? 0 : at);
  if (at == std::string_view::npos || plus == std::string_view::npos) {
    throw std::invalid_argument("--faults " + std::string(key) + ": expected " + (legs ? "LEG" : "BUS") + "@FROM+FOR (seconds), got '" + std::string(v) + "'");
  }
  const std::string_view who = v.substr(0, at);
  FaultWindow w;
  const auto named = std::find(targets.begin(), targets.end(), who);
  if (named != targets.end()) {
    w.target = static_cast<std::size_t>(named - targets.begin());
  } else {
    double index = 0.0;
    const auto [end, ec] = std::from_chars(who.data(), who.data() + who.size(), index);
    if (ec != std::errc{} || end != who.data() + who.size()) {
      std::string known;
      for (const std::string& t : targets) known += (known.empty() ? "" : ", ") + t;
      throw std::invalid_argument("--faults " + std::string(key) + ": unknown " + (legs ? "leg" : "bus") + " '" + std::string(who) + "' (" +
                                  known + ", or an index)");
    }
    const double i = number(key, who, 0, static_cast<double>(targets.size()) - 1);
    if (i != static_cast<double>(static_cast<std::size_t>(i))) throw std::invalid_argument("--faults " + std::string(key) + ": not an index: '" + std::string(who) + "'");
    w.target = static_cast<std::size_t>(i);
  }
  w.from_s = number(key, v.substr(at + 1, plus - at - 1), 0, 1e6);
  w.for_s = number(key, v.substr(plus + 1), 0, 1e6);
  return w;
}

}  // namespace

FaultPlan parse_faults(const std::string& text, const std::vector<std::string>& bus_names) {
  FaultPlan p;
  const std::vector<std::string> legs{"0", "1", "2", "3", "4", "5"};
  std::string_view rest = text;
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) throw std::invalid_argument("--faults: expected KEY=VALUE, got '" + std::string(item) + "'");
    const std::string_view k = item.substr(0, eq);
    const std::string_view v = item.substr(eq + 1);
    if (k == "seed") {
      p.seed = static_cast<std::uint64_t>(number(k, v, 0, 9.007199254740992e15));
    } else if (k == "loss") {
      p.loss = number(k, v, 0, 1);
    } else if (k == "burst") {
      p.burst = number(k, v, 0, 1);
    } else if (k == "burst-frames") {
      p.burst_frames = static_cast<std::uint32_t>(number(k, v, 1, 1000));
    } else if (k == "delay") {
      p.delay_s = number(k, v, 0, 1000) * 1e-3;
    } else if (k == "jitter") {
      p.jitter_s = number(k, v, 0, 1000) * 1e-3;
    } else if (k == "duplicate") {
      p.duplicate = number(k, v, 0, 1);
    } else if (k == "reorder") {
      p.reorder = number(k, v, 0, 1);
    } else if (k == "corrupt") {
      p.corrupt = number(k, v, 0, 1);
    } else if (k == "corrupt-bits") {
      p.corrupt_bits = static_cast<std::uint32_t>(number(k, v, 1, 8));
    } else if (k == "bus-off") {
      p.bus_off.push_back(window(k, v, bus_names, false));
    } else if (k == "babble") {
      p.babble.push_back(window(k, v, bus_names, false));
    } else if (k == "servo-stop") {
      p.servo_stop.push_back(window(k, v, legs, true));
    } else {
      throw std::invalid_argument("--faults: unknown fault '" + std::string(k) +
                                  "' (seed, loss, burst, burst-frames, delay, jitter, duplicate, reorder, corrupt, corrupt-bits, bus-off, babble, servo-stop)");
    }
  }
  return p;
}

std::string to_string(const FaultPlan& p, const std::vector<std::string>& bus_names) {
  std::string s = "seed=" + std::to_string(p.seed);
  char buf[96];
  const auto add = [&](const char* key, double v, double scale = 1.0) {
    if (v == 0.0) return;
    std::snprintf(buf, sizeof buf, ",%s=%g", key, v * scale);
    s += buf;
  };
  add("loss", p.loss);
  add("burst", p.burst);
  if (p.burst > 0) add("burst-frames", p.burst_frames);
  add("delay", p.delay_s, 1e3);
  add("jitter", p.jitter_s, 1e3);
  add("duplicate", p.duplicate);
  add("reorder", p.reorder);
  add("corrupt", p.corrupt);
  if (p.corrupt > 0) add("corrupt-bits", p.corrupt_bits);
  const auto windows = [&](const char* key, const std::vector<FaultWindow>& ws, bool legs) {
    for (const FaultWindow& w : ws) {
      const std::string who = legs || w.target >= bus_names.size() ? std::to_string(w.target) : bus_names[w.target];
      std::snprintf(buf, sizeof buf, ",%s=%s@%g+%g", key, who.c_str(), w.from_s, w.for_s);
      s += buf;
    }
  };
  windows("bus-off", p.bus_off, false);
  windows("babble", p.babble, false);
  windows("servo-stop", p.servo_stop, true);
  return s;
}

}  // namespace boogie::bus
