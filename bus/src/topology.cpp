#include "boogie/bus/topology.hpp"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <map>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "boogie/bus/timing.hpp"

namespace boogie::bus {

namespace {

using can::Node;

bool on_every_bus(Node n) { return n == Node::kFirmware || n == Node::kSimulator; }

bool has(const BusSpec& b, Node n) { return on_every_bus(n) || std::find(b.nodes.begin(), b.nodes.end(), n) != b.nodes.end(); }

/// Every node that must sit on exactly one bus.
std::vector<Node> device_nodes() {
  std::vector<Node> nodes{Node::kHost, Node::kImu};
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    nodes.push_back(can::servo_node(leg));
    nodes.push_back(can::foot_node(leg));
  }
  return nodes;
}

BusSpec fd_bus(std::string name, std::vector<Node> nodes) {
  return {std::move(name), BusKind::kFd, 1e6, 5e6, std::move(nodes)};
}

std::vector<Node> leg_nodes(std::size_t leg) { return {can::servo_node(leg), can::foot_node(leg)}; }

}  // namespace

Topology Topology::default_fd() {
  Topology t;
  for (std::size_t b = 0; b < can::kDefaultBuses; ++b) {
    std::vector<Node> nodes;
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      if (can::default_bus_of_leg(leg) != b) continue;
      const std::vector<Node> own = leg_nodes(leg);
      nodes.insert(nodes.end(), own.begin(), own.end());
    }
    if (b == 0) nodes.push_back(Node::kHost);
    if (b == 1) nodes.push_back(Node::kImu);
    t.buses.push_back(fd_bus("can" + std::to_string(b), nodes));
  }
  return t;
}

Topology Topology::classic_per_leg() {
  Topology t;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    std::vector<Node> nodes = leg_nodes(leg);
    if (leg == 0) nodes.push_back(Node::kHost);
    if (leg == 2) nodes.push_back(Node::kImu);
    t.buses.push_back({"can" + std::to_string(leg), BusKind::kClassic, 1e6, 1e6, nodes});
  }
  return t;
}

std::string node_name(Node n) {
  switch (n) {
    case Node::kFirmware: return "fw";
    case Node::kSimulator: return "sim";
    case Node::kHost: return "host";
    case Node::kImu: return "imu";
    default: break;
  }
  const auto v = static_cast<unsigned>(n);
  if (v >= 0x10 && v < 0x10 + robot::kNumLegs) return "servo" + std::to_string(v - 0x10 + 1);
  if (v >= 0x18 && v < 0x18 + robot::kNumLegs) return "foot" + std::to_string(v - 0x18 + 1);
  return "node" + std::to_string(v);
}

bool parse_node(std::string_view text, Node& n) {
  for (Node candidate : {Node::kFirmware, Node::kSimulator, Node::kHost, Node::kImu}) {
    if (text == node_name(candidate)) {
      n = candidate;
      return true;
    }
  }
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    for (Node candidate : {can::servo_node(leg), can::foot_node(leg)}) {
      if (text == node_name(candidate)) {
        n = candidate;
        return true;
      }
    }
  }
  return false;
}

namespace {

/// A char iterator that reports how far the JSON lexer has read.
struct CountingIterator {
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;
  const char* p;
  std::size_t* read;
  reference operator*() const { return *p; }
  CountingIterator& operator++() {
    ++p;
    ++*read;
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator old = *this;
    ++*this;
    return old;
  }
  bool operator==(const CountingIterator& o) const { return p == o.p; }
  bool operator!=(const CountingIterator& o) const { return p != o.p; }
};

/// SAX events that only note the line of every key and array element, by its path
/// ("buses[1].nominal_bps"): nlohmann's DOM keeps no positions.
class LineIndex : public nlohmann::json_sax<nlohmann::json> {
 public:
  LineIndex(std::string_view text, const std::size_t& read) : text_(text), read_(read) {}
  int line(const std::string& path) const {
    const auto it = lines_.find(path);
    return it == lines_.end() ? 0 : it->second;
  }

  bool null() override { return scalar(); }
  bool boolean(bool) override { return scalar(); }
  bool number_integer(number_integer_t) override { return scalar(); }
  bool number_unsigned(number_unsigned_t) override { return scalar(); }
  bool number_float(number_float_t, const string_t&) override { return scalar(); }
  bool string(string_t&) override { return scalar(); }
  bool binary(binary_t&) override { return scalar(); }
  bool start_object(std::size_t) override { return open(false); }
  bool key(string_t& k) override {
    stack_.back().key = k;
    lines_[path()] = current_line();
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  struct Level {
    std::string prefix;
    bool array;
    std::size_t index;
    std::string key;
  };
  std::string path() const {
    if (stack_.empty()) return "";
    const Level& l = stack_.back();
    if (l.array) return l.prefix + "[" + std::to_string(l.index) + "]";
    return l.prefix.empty() ? l.key : l.prefix + "." + l.key;
  }
  bool in_array() const { return !stack_.empty() && stack_.back().array; }
  /// An array element's line is where it starts; the array's index moves on once it ends.
  bool scalar() {
    if (in_array()) {
      lines_[path()] = current_line();
      ++stack_.back().index;
    }
    return true;
  }
  bool open(bool array) {
    const std::string p = path();
    if (in_array()) lines_[p] = current_line();
    stack_.push_back({p, array, 0, {}});
    return true;
  }
  bool close() {
    stack_.pop_back();
    if (in_array()) ++stack_.back().index;
    return true;
  }
  /// The line the lexer has read to: counted on from the last call (the lexer only moves on),
  /// not from the start each time, which made the pass quadratic in the file's size.
  int current_line() {
    const std::size_t end = std::min(read_, text_.size());
    if (end > counted_) {
      line_ += static_cast<int>(std::count(text_.begin() + static_cast<std::ptrdiff_t>(counted_), text_.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
      counted_ = end;
    }
    return line_;
  }

  std::string_view text_;
  const std::size_t& read_;
  std::size_t counted_ = 0;
  int line_ = 1;
  std::vector<Level> stack_;
  std::map<std::string, int> lines_;
};

}  // namespace

Topology load_topology(const std::string& spec) {
  if (spec == "default") return Topology::default_fd();
  if (spec == "classic-per-leg") return Topology::classic_per_leg();
  std::ifstream in(spec);
  if (!in) throw std::runtime_error("topology '" + spec + "' is neither default, classic-per-leg nor a readable file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return load_topology_text(text, spec);
}

Topology load_topology_text(std::string_view text, std::string_view name_for_errors) {
  const std::string spec(name_for_errors);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(spec + ": not JSON (" + std::string(e.what()) + ")");
  }
  // Every error names the file, the line and the field. The lines come from a second, SAX pass
  // (nlohmann's DOM keeps no positions), made only once there is an error to report.
  const auto fail = [&](const std::string& field, const std::string& what) -> void {
    std::size_t read = 0;
    LineIndex lines(text, read);
    nlohmann::json::sax_parse(CountingIterator{text.data(), &read}, CountingIterator{text.data() + text.size(), &read}, &lines);
    const int line = lines.line(field);
    throw std::runtime_error(spec + ":" + (line > 0 ? std::to_string(line) : std::string("?")) + ": " + field + ": " + what);
  };
  const auto number = [&](const nlohmann::json& obj, const std::string& prefix, const char* key, double fallback, double lo, double hi) {
    const std::string field = prefix.empty() ? key : prefix + "." + key;
    if (!obj.contains(key)) return fallback;
    if (!obj[key].is_number()) fail(field, "must be a number");
    const double v = obj[key].get<double>();
    if (!(v >= lo && v <= hi)) {
      char range[96];
      std::snprintf(range, sizeof range, "must be in [%g, %g], got %g", lo, hi, v);
      fail(field, range);
    }
    return v;
  };
  const auto only_keys = [&](const nlohmann::json& obj, const std::string& prefix, std::initializer_list<const char*> known) {
    for (const auto& item : obj.items()) {
      // A named key, not a structured binding: clang 14 cannot capture bindings in a lambda (C++20).
      const std::string& key = item.key();
      if (std::none_of(known.begin(), known.end(), [&](const char* k) { return key == k; })) {
        fail(prefix.empty() ? key : prefix + "." + key, "unknown field");
      }
    }
  };
  if (!j.is_object()) fail("", "the topology is a JSON object with \"buses\"");
  only_keys(j, "", {"rate_hz", "buses"});
  Topology t;
  t.rate_hz = number(j, "", "rate_hz", 1000.0, 1.0, 10000.0);
  if (!j.contains("buses") || !j["buses"].is_array() || j["buses"].empty()) fail("buses", "must be a non-empty array of buses");
  for (std::size_t i = 0; i < j["buses"].size(); ++i) {
    const nlohmann::json& jb = j["buses"][i];
    const std::string at = "buses[" + std::to_string(i) + "]";
    if (!jb.is_object()) fail(at, "must be an object with name, kind, nominal_bps, data_bps and nodes");
    only_keys(jb, at, {"name", "kind", "nominal_bps", "data_bps", "nodes"});
    BusSpec b;
    if (!jb.contains("name") || !jb["name"].is_string() || jb["name"].get<std::string>().empty()) fail(at + ".name", "must be a non-empty string");
    b.name = jb["name"].get<std::string>();
    for (const BusSpec& other : t.buses) {
      if (other.name == b.name) fail(at + ".name", "'" + b.name + "' names two buses");
    }
    const std::string kind = jb.contains("kind") && jb["kind"].is_string() ? jb["kind"].get<std::string>() : jb.contains("kind") ? "?" : "fd";
    if (kind == "classic") b.kind = BusKind::kClassic;
    else if (kind != "fd") fail(at + ".kind", "kind must be classic or fd, got " + kind);
    b.nominal_bps = number(jb, at, "nominal_bps", 1e6, 1e4, 1e6);
    b.data_bps = number(jb, at, "data_bps", b.kind == BusKind::kFd ? 5e6 : b.nominal_bps, b.nominal_bps, 1.2e7);
    if (!jb.contains("nodes") || !jb["nodes"].is_array()) fail(at + ".nodes", "must be an array of node names");
    for (std::size_t k = 0; k < jb["nodes"].size(); ++k) {
      const std::string field = at + ".nodes[" + std::to_string(k) + "]";
      if (!jb["nodes"][k].is_string()) fail(field, "must be a node name");
      const std::string name = jb["nodes"][k].get<std::string>();
      Node n{};
      if (!parse_node(name, n)) fail(field, "unknown node '" + name + "'");
      if (on_every_bus(n)) fail(field, name + " sits on every bus; do not list it");
      b.nodes.push_back(n);
    }
    t.buses.push_back(b);
  }
  return t;
}

bool carries(const BusSpec& b, const can::MessageSpec& m) {
  switch (m.kind) {
    case can::Kind::kEStop:
    case can::Kind::kSync: return true;
    case can::Kind::kLegCommand: return has(b, can::servo_node(m.id - can::kIdLegCommand));
    case can::Kind::kHostMode:
    case can::Kind::kHostMotion: return has(b, Node::kHost);
    case can::Kind::kServoFeedback: return has(b, can::servo_node((m.id - can::kIdServoFeedback) / robot::kJointsPerLeg));
    case can::Kind::kFoot: return has(b, can::foot_node(m.id - can::kIdFoot));
    case can::Kind::kImuAttitude:
    case can::Kind::kImuRate:
    case can::Kind::kImuAccel: return has(b, Node::kImu);
    case can::Kind::kHeartbeat: return has(b, m.sender);
  }
  return false;
}

void validate(const Topology& t) {
  if (t.buses.empty()) throw std::runtime_error("the topology has no bus");
  for (Node n : device_nodes()) {
    const auto count = std::count_if(t.buses.begin(), t.buses.end(), [&](const BusSpec& b) { return has(b, n); });
    if (count != 1) {
      throw std::runtime_error("node " + node_name(n) + " sits on " + std::to_string(count) + " buses (it must sit on exactly one)");
    }
  }
  for (const BusSpec& b : t.buses) {
    for (const can::MessageSpec& m : can::kMessages) {
      if (b.kind == BusKind::kClassic && carries(b, m) && m.len > can::kClassicMaxData) {
        throw std::runtime_error("bus " + b.name + " is classic CAN but carries " + std::to_string(m.len) + "-byte frames");
      }
    }
  }
}

std::vector<BusLoad> worst_case_load(const Topology& t) {
  validate(t);
  std::vector<BusLoad> loads;
  for (const BusSpec& b : t.buses) {
    BusLoad l;
    l.bus = b;
    double busy_s_per_s = 0.0;
    for (const can::MessageSpec& m : can::kMessages) {
      if (!carries(b, m)) continue;
      const double per_s = t.rate_hz / m.period_ticks;
      const double frame_s = b.kind == BusKind::kClassic ? classic_frame_s(m.len, b.nominal_bps)
                                                          : fd_frame_s(can::fd_frame_length(m.len), b.nominal_bps, b.data_bps);
      l.messages.push_back({&m, per_s, frame_s});
      l.frames_per_s += per_s;
      busy_s_per_s += per_s * frame_s;
    }
    l.load = busy_s_per_s;
    l.bits_per_s = busy_s_per_s * b.nominal_bps;
    loads.push_back(l);
  }
  return loads;
}

std::vector<std::size_t> bus_by_id(const Topology& t) {
  std::vector<std::size_t> bus(can::kMaxStandardId + 1, 0);
  for (const can::MessageSpec& m : can::kMessages) {
    for (std::size_t b = 0; b < t.buses.size(); ++b) {
      if (carries(t.buses[b], m)) {
        bus[m.id] = b;
        break;
      }
    }
  }
  return bus;
}

}  // namespace boogie::bus
