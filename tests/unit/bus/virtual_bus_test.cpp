// The userspace virtual bus: delivery, transmission time, arbitration, load, processes, and the
// errors of open_port.
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <thread>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "boogie/bus/local_bus.hpp"
#include "boogie/bus/port.hpp"
#include "boogie/bus/proxy.hpp"
#include "boogie/bus/timing.hpp"
#include "boogie/bus/virtual_bus.hpp"

namespace boogie::bus {
namespace {

constexpr int kWaitMs = 5000;  // a generous bound: every wait below ends when a frame arrives

/// A bus name unique to this test process.
std::string unique(const std::string& base) { return base + "-" + std::to_string(::getpid()); }

can::Frame frame(std::uint16_t id, std::uint8_t len, bool fd = false) {
  can::Frame f;
  f.id = id;
  f.len = len;
  f.fd = fd;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(id + i);
  return f;
}

BusSpec fd_spec() { return {"", BusKind::kFd, 1e6, 5e6, {}}; }

TEST(VirtualBus, DeliversToEveryOtherNodeAfterItsTransmissionTime) {
  const std::string name = unique("deliver");
  VirtualBusServer server(name, fd_spec(), BusClock::kVirtual);
  auto a = open_port("virtual:" + name, true);
  auto b = open_port("virtual:" + name, true);
  auto c = open_port("virtual:" + name, true);
  a->send(frame(0x123, 8, true));
  a->send(frame(0x124, 4, true));
  Received r;
  for (Port* p : {b.get(), c.get()}) {
    ASSERT_TRUE(p->receive(r, kWaitMs));
    EXPECT_EQ(r.frame.id, 0x123);
    EXPECT_EQ(r.frame.len, 8);
    EXPECT_TRUE(r.frame.fd);
    EXPECT_EQ(r.frame.data[7], static_cast<std::uint8_t>(0x123 + 7));
    EXPECT_EQ(r.t_ns, 55'800U);  // starts at bus time 0, takes 55.8 µs (FD 1/5 Mbit/s, 8 bytes)
    ASSERT_TRUE(p->receive(r, kWaitMs));
    EXPECT_EQ(r.frame.id, 0x124);
    EXPECT_EQ(r.t_ns, 55'800U + 47'800U);  // back to back: + a 4-byte frame
  }
  EXPECT_FALSE(a->receive(r, 0));  // the sender does not hear itself
  const VirtualBusStats s = server.stats();
  EXPECT_EQ(s.frames, 2U);
  EXPECT_EQ(s.busy_ns, 55'800U + 47'800U);
  EXPECT_DOUBLE_EQ(s.load(), 1.0);
}

// In lock-step a node's burst (one message) crosses the wire whole, and every other node gets
// what it delivered in one message: a reader that waited once holds all of it, in id order, each
// frame stamped with its own end on the wire.
TEST(VirtualBus, ABurstArrivesInOneMessage) {
  const std::string name = unique("burst");
  VirtualBusServer server(name, fd_spec(), BusClock::kVirtual);
  auto a = open_port("virtual:" + name, true);
  auto b = open_port("virtual:" + name, true);
  std::vector<can::Frame> burst;
  for (const std::uint16_t id : std::vector<std::uint16_t>{0x205, 0x201, 0x203, 0x202, 0x204}) burst.push_back(frame(id, 8, true));
  a->send(burst.data(), burst.size());
  Received r;
  ASSERT_TRUE(b->receive(r, kWaitMs));
  EXPECT_EQ(r.frame.id, 0x201);
  EXPECT_TRUE(b->holds_frames());  // the other four came with it
  std::uint64_t last_ns = r.t_ns;
  for (const std::uint16_t id : std::vector<std::uint16_t>{0x202, 0x203, 0x204, 0x205}) {
    ASSERT_TRUE(b->holds_frames());
    ASSERT_TRUE(b->receive(r, 0));
    EXPECT_EQ(r.frame.id, id);
    EXPECT_EQ(r.t_ns, last_ns + 55'800U);  // back to back, 8-byte FD frames
    last_ns = r.t_ns;
  }
  EXPECT_FALSE(b->holds_frames());
  EXPECT_FALSE(b->receive(r, 0));
}

TEST(VirtualBus, TheLowestIdWinsWhenTheBusFrees) {
  // A slow classic bus (2 kbit/s: 67.5 ms per 8-byte frame) in real time: the first frame is on
  // the wire while three more queue up (sent microseconds later); they follow in id order, back
  // to back.
  const std::string name = unique("arbitration");
  VirtualBusServer server(name, {"", BusKind::kClassic, 2e3, 2e3, {}}, BusClock::kRealTime);
  auto a = open_port("virtual:" + name, false);
  auto b = open_port("virtual:" + name, false);
  auto listener = open_port("virtual:" + name, false);
  a->send(frame(0x300, 8));
  b->send(frame(0x250, 8));
  a->send(frame(0x200, 8));
  b->send(frame(0x100, 8));
  std::vector<std::uint16_t> order;
  std::vector<std::uint64_t> t;
  Received r;
  while (order.size() < 4 && listener->receive(r, kWaitMs)) {
    order.push_back(r.frame.id);
    t.push_back(r.t_ns);
  }
  ASSERT_EQ(order.size(), 4U);
  EXPECT_EQ(order, (std::vector<std::uint16_t>{0x300, 0x100, 0x200, 0x250}));
  for (std::size_t i = 1; i < 4; ++i) EXPECT_EQ(t[i] - t[i - 1], 67'500'000U) << i;  // 135 bits at 2 kbit/s
}

TEST(VirtualBus, MeasuresItsLoad) {
  const std::string name = unique("load");
  VirtualBusServer server(name, fd_spec(), BusClock::kVirtual);
  auto a = open_port("virtual:" + name, true);
  auto b = open_port("virtual:" + name, true);
  for (int i = 0; i < 100; ++i) a->send(frame(static_cast<std::uint16_t>(0x200 + i % 18), 8, true));
  Received r;
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(b->receive(r, kWaitMs));
  const VirtualBusStats s = server.stats();
  EXPECT_EQ(s.frames, 100U);
  EXPECT_EQ(s.busy_ns, 100U * 55'800U);
  EXPECT_EQ(s.frames_by_id.at(0x200), 6U);  // ids 0x200..0x211, 100 frames: 0x200 six times
  EXPECT_DOUBLE_EQ(s.load(), 1.0);          // back to back
}

TEST(VirtualBus, OneServerKeepsItsBusesApart) {
  // Two buses from one server thread: a frame stays on its own bus, and each wire has its own
  // clock (both first frames end at 55.8 µs, neither waits for the other).
  const std::string a_name = unique("apart-a");
  const std::string b_name = unique("apart-b");
  VirtualBusServer server({a_name, b_name}, {fd_spec(), fd_spec()}, BusClock::kVirtual);
  ASSERT_EQ(server.size(), 2U);
  auto a_tx = open_port("virtual:" + a_name, true);
  auto a_rx = open_port("virtual:" + a_name, true);
  auto b_tx = open_port("virtual:" + b_name, true);
  auto b_rx = open_port("virtual:" + b_name, true);
  a_tx->send(frame(0x300, 8, true));
  b_tx->send(frame(0x301, 8, true));
  Received r;
  ASSERT_TRUE(a_rx->receive(r, kWaitMs));
  EXPECT_EQ(r.frame.id, 0x300);
  EXPECT_EQ(r.t_ns, 55'800U);
  ASSERT_TRUE(b_rx->receive(r, kWaitMs));
  EXPECT_EQ(r.frame.id, 0x301);
  EXPECT_EQ(r.t_ns, 55'800U);
  EXPECT_FALSE(a_rx->receive(r, 0));
  EXPECT_FALSE(b_rx->receive(r, 0));
  EXPECT_EQ(server.stats(0).frames, 1U);
  EXPECT_EQ(server.stats(1).frames_by_id.at(0x301), 1U);
}

TEST(VirtualBus, ConnectsNodesInOtherProcesses) {
  const std::string name = unique("processes");
  VirtualBusServer server(name, fd_spec(), BusClock::kVirtual);
  auto parent = open_port("virtual:" + name, true);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int code = 0;
    try {
      auto p = open_port("virtual:" + name, true);
      for (int i = 0; i < 10; ++i) p->send(frame(static_cast<std::uint16_t>(0x100 + i), 8, true));
      Received r;
      code = p->receive(r, kWaitMs) && r.frame.id == 0x042 ? 0 : 3;  // the parent's answer
    } catch (...) {
      code = 4;
    }
    ::_exit(code);
  }
  Received r;
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(parent->receive(r, kWaitMs));
    EXPECT_EQ(r.frame.id, 0x100 + i);
  }
  parent->send(frame(0x042, 2, true));
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

std::string error_of(const std::string& url) {
  try {
    open_port(url, true);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

bool kernel_has_can() {
  const int fd = ::socket(29 /* PF_CAN */, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd >= 0) ::close(fd);
  return fd >= 0;
}

TEST(OpenPort, SaysClearlyWhatIsWrong) {
  EXPECT_NE(error_of("tcp:vcan0").find("expected socketcan:IFACE or virtual:NAME"), std::string::npos);
  EXPECT_NE(error_of("vcan0").find("expected socketcan:IFACE or virtual:NAME"), std::string::npos);
  EXPECT_NE(error_of("virtual:").find("must be 1-40"), std::string::npos);
  EXPECT_NE(error_of("virtual:no/slash").find("must be 1-40"), std::string::npos);
  EXPECT_NE(error_of("virtual:" + unique("nobody")).find("no virtual bus"), std::string::npos);
  if (kernel_has_can()) {
    EXPECT_NE(error_of("socketcan:boogie-absent").find("no CAN interface 'boogie-absent'"), std::string::npos);
  } else {
    EXPECT_EQ(error_of("socketcan:vcan0"), "no CAN support in this kernel: use --can virtual:NAME");
    EXPECT_EQ(default_can_url(), "virtual:boogie");
  }
  const std::string name = unique("taken");
  VirtualBusServer first(name, fd_spec(), BusClock::kVirtual);
  try {
    VirtualBusServer second(name, fd_spec(), BusClock::kVirtual);
    ADD_FAILURE() << "two servers for one bus";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("already served"), std::string::npos) << e.what();
  }
}

// Fault injection (faults.hpp): a lost frame reaches the other nodes as a withheld notice — its
// id, no data — and a corrupted one with one or two bits flipped; the same seed hits the same
// frames; the plan needs the lock-step bus.
TEST(VirtualBus, InjectsLossAsWithheldNoticesAndCorruptionAsFlippedBits) {
  FaultPlan lossy;
  lossy.loss = 0.5;
  lossy.seed = 11;
  const auto run = [](const FaultPlan& plan, const std::string& name) {
    VirtualBusServer server(std::vector<std::string>{name}, std::vector<BusSpec>{fd_spec()}, BusClock::kVirtual, 1'000'000, plan);
    auto a = open_port("virtual:" + name, true);
    auto b = open_port("virtual:" + name, true);
    std::vector<can::Frame> sent;
    for (std::uint16_t i = 0; i < 200; ++i) sent.push_back(frame(static_cast<std::uint16_t>(0x300 + i % 16), 8, true));
    a->send(sent.data(), sent.size());
    std::vector<Received> got;
    Received r;
    while (got.size() < sent.size() && b->receive(r, kWaitMs)) got.push_back(r);
    EXPECT_EQ(got.size(), sent.size()) << "one frame or one notice for each";
    return std::make_pair(got, server.fault_counters());
  };
  const auto [first, counters] = run(lossy, unique("loss-a"));
  std::size_t notices = 0;
  for (const Received& x : first) {
    if (x.withheld) {
      ++notices;
      EXPECT_EQ(x.frame.len, 0);
      EXPECT_GE(x.frame.id, 0x300);
    }
  }
  EXPECT_EQ(notices, counters.lost);
  EXPECT_EQ(counters.notices, counters.lost);
  EXPECT_GT(notices, 60U);
  EXPECT_LT(notices, 140U);
  // The same seed: the same frames — each id's k-th frame has the same fate (the order in which
  // ids reach the wire follows the threads, what happens to each frame does not).
  const auto fates = [](const std::vector<Received>& got) {
    std::map<std::uint16_t, std::vector<bool>> by_id;
    for (const Received& x : got) by_id[x.frame.id].push_back(x.withheld);
    return by_id;
  };
  EXPECT_EQ(fates(first), fates(run(lossy, unique("loss-b")).first));

  FaultPlan corrupt;
  corrupt.corrupt = 1.0;
  const auto [bad, c] = run(corrupt, unique("corrupt"));
  EXPECT_EQ(c.corrupted, bad.size());
  for (const Received& x : bad) {
    const can::Frame ok = frame(x.frame.id, 8, true);
    int flipped = 0;
    for (std::size_t k = 0; k < 8; ++k) flipped += __builtin_popcount(static_cast<unsigned>(ok.data[k] ^ x.frame.data[k]));
    EXPECT_GE(flipped, 1);
    EXPECT_LE(flipped, 2);
  }
  EXPECT_THROW(VirtualBusServer(std::vector<std::string>{unique("rt")}, std::vector<BusSpec>{fd_spec()}, BusClock::kRealTime, 0, lossy),
               std::invalid_argument);
}

// The proxy node between two fault-free lock-step buses: what the firmware's side hears of the
// plant's frames is what the faulty bus delivers — the same frames lost (as notices) for the
// same seed — and a frame a faulty segment upstream already marked passes on as it is.
TEST(FaultProxy, InjectsWhatTheFaultyBusInjectsAndPassesMarkedFramesOn) {
  const std::string fw_name = unique("proxy-fw");
  const std::string plant_name = unique("proxy-plant");
  const auto bridge = [&](const FaultPlan& plan, const auto& exchange) {
    VirtualBusServer fw_bus(std::vector<std::string>{fw_name}, std::vector<BusSpec>{fd_spec()}, BusClock::kVirtual, 1'000'000);
    VirtualBusServer plant_bus(std::vector<std::string>{plant_name}, std::vector<BusSpec>{fd_spec()}, BusClock::kVirtual, 1'000'000);
    std::vector<std::unique_ptr<Port>> fw_side, plant_side;
    fw_side.push_back(open_port("virtual:" + fw_name, true));
    plant_side.push_back(open_port("virtual:" + plant_name, true));
    FaultProxy proxy(std::move(fw_side), std::move(plant_side), std::vector<BusSpec>{fd_spec()}, 1'000'000, plan);
    std::atomic<bool> stop{false};
    std::thread carrier([&] { proxy.run(stop); });
    auto firmware = open_port("virtual:" + fw_name, true);
    auto plant = open_port("virtual:" + plant_name, true);
    exchange(*firmware, *plant);
    stop = true;
    carrier.join();
    return proxy.counters(0);
  };
  FaultPlan lossy;
  lossy.loss = 0.5;
  lossy.seed = 11;
  std::vector<Received> heard;
  const FaultCounters c = bridge(lossy, [&](Port& firmware, Port& plant) {
    std::vector<can::Frame> sent;
    for (std::uint16_t i = 0; i < 200; ++i) sent.push_back(frame(static_cast<std::uint16_t>(0x300 + i % 16), 8, true));
    plant.send(sent.data(), sent.size());
    Received r;
    while (heard.size() < sent.size() && firmware.receive(r, kWaitMs)) heard.push_back(r);
    // ... and back: a frame of the firmware's reaches the plant (or its notice does).
    firmware.send(frame(0x100, 8, true));
    ASSERT_TRUE(plant.receive(r, kWaitMs));
    EXPECT_EQ(r.frame.id, 0x100);
  });
  ASSERT_EQ(heard.size(), 200U) << "one frame or one notice for each";
  std::map<std::uint16_t, std::vector<bool>> fates;
  std::size_t notices = 0;
  for (const Received& x : heard) {
    fates[x.frame.id].push_back(x.withheld);
    if (x.withheld) {
      ++notices;
      EXPECT_EQ(x.frame.len, 0);
    }
  }
  EXPECT_EQ(notices, c.lost - (c.lost > notices ? 1U : 0U)) << "the firmware's one frame may be lost too";
  EXPECT_GT(notices, 60U);
  // The faulty virtual bus with the same plan: the same frames lost.
  const std::string name = unique("proxy-direct");
  VirtualBusServer direct(std::vector<std::string>{name}, std::vector<BusSpec>{fd_spec()}, BusClock::kVirtual, 1'000'000, lossy);
  auto a = open_port("virtual:" + name, true);
  auto b = open_port("virtual:" + name, true);
  std::vector<can::Frame> sent;
  for (std::uint16_t i = 0; i < 200; ++i) sent.push_back(frame(static_cast<std::uint16_t>(0x300 + i % 16), 8, true));
  a->send(sent.data(), sent.size());
  std::map<std::uint16_t, std::vector<bool>> direct_fates;
  Received r;
  for (std::size_t n = 0; n < sent.size() && b->receive(r, kWaitMs); ++n) direct_fates[r.frame.id].push_back(r.withheld);
  EXPECT_EQ(fates, direct_fates);

  FaultPlan corrupt;
  corrupt.corrupt = 1.0;
  const FaultCounters c2 = bridge(corrupt, [&](Port& firmware, Port& plant) {
    Received late;
    late.frame = frame(0x301, 8, true);
    late.late = true;
    plant.forward(late);  // marked by a segment upstream: passed on, not corrupted again
    Received r2;
    ASSERT_TRUE(firmware.receive(r2, kWaitMs));
    EXPECT_TRUE(r2.late);
    EXPECT_EQ(r2.frame.data, late.frame.data);
  });
  EXPECT_EQ(c2.corrupted, 0U);
}

// The in-process bus: a frame is in every other port's inbox, in order, as send() returns; the
// bus counts its worst-case time and logs it; a port never waits.
TEST(LocalBus, DeliversAtOnceInOrderToEveryOtherPortAndCountsTheWire) {
  LocalBus buses(std::vector<BusSpec>{fd_spec(), {"", BusKind::kClassic, 1e6, 1e6, {}}}, 1'000'000);
  auto a = buses.attach(0);
  auto b = buses.attach(0);
  auto c = buses.attach(0);
  auto other = buses.attach(1);
  const auto log = std::filesystem::temp_directory_path() / unique("local-bus.log");
  buses.log_to(0, log.string(), "can0");
  a->send(frame(0x300, 8));
  a->send(frame(0x100, 12));
  Received r;
  for (Port* p : {b.get(), c.get()}) {
    ASSERT_TRUE(p->receive(r, kWaitMs));
    EXPECT_EQ(r.frame.id, 0x300);  // in the order sent, not by id
    EXPECT_TRUE(r.frame.fd) << "an FD bus carries FD frames";
    ASSERT_TRUE(p->receive(r, 0));
    EXPECT_EQ(r.frame.id, 0x100);
    EXPECT_EQ(r.frame.data, frame(0x100, 12).data);
    EXPECT_FALSE(p->receive(r, kWaitMs)) << "nothing more, and no wait";
  }
  EXPECT_FALSE(a->receive(r, 0)) << "a node does not hear itself";
  EXPECT_FALSE(other->receive(r, 0)) << "nor another bus";
  const VirtualBusStats st = buses.stats(0);
  EXPECT_EQ(st.frames, 2U);
  const double expected_s = fd_frame_s(can::fd_frame_length(8), 1e6, 5e6) + fd_frame_s(can::fd_frame_length(12), 1e6, 5e6);
  EXPECT_NEAR(static_cast<double>(st.busy_ns), expected_s * 1e9, 2.0);
  EXPECT_EQ(st.frames_by_id.at(0x100), 1U);
  EXPECT_EQ(buses.close_log(0), 2U);
  std::ifstream in(log);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_NE(line.find("can0 300##1"), std::string::npos) << line;
  std::filesystem::remove(log);
  EXPECT_THROW(other->send(frame(0x100, 12)), std::runtime_error) << "12 bytes on a classic bus";
}

}  // namespace
}  // namespace boogie::bus
