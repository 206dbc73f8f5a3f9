// Worst-case bus load against a hand computation, and topology files.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "boogie/bus/timing.hpp"
#include "boogie/bus/topology.hpp"

namespace boogie::bus {
namespace {

TEST(Timing, FrameLengthsByHand) {
  // Classic: 47 + 8n + ⌊(33 + 8n)/4⌋.
  EXPECT_EQ(classic_frame_bits(0), 47 + 8);
  EXPECT_EQ(classic_frame_bits(4), 47 + 32 + 16);
  EXPECT_EQ(classic_frame_bits(8), 47 + 64 + 24);  // 135: the 8-byte frame everybody quotes
  // FD, 8 bytes: 33 nominal bits; data 5 + 64 + (21 − 4) + 4 + 17 + 6 + 1 = 114.
  EXPECT_EQ(fd_frame_bits(8).nominal, 33);
  EXPECT_EQ(fd_frame_bits(8).data, 114);
  EXPECT_EQ(fd_frame_bits(4).data, 5 + 32 + 9 + 4 + 17 + 6 + 1);
  // Above 16 bytes the CRC is 21 bits with 7 fixed stuff bits: 64 bytes.
  EXPECT_EQ(fd_frame_bits(64).data, 5 + 512 + (533 / 4 - 4) + 4 + 21 + 7 + 1);
  EXPECT_NEAR(fd_frame_s(8, 1e6, 5e6), 55.8e-6, 1e-12);
  EXPECT_NEAR(classic_frame_s(8, 1e6), 135e-6, 1e-12);
}

double load_of(const std::vector<BusLoad>& loads, const std::string& bus) {
  for (const BusLoad& l : loads) {
    if (l.bus.name == bus) return l.load;
  }
  throw std::runtime_error("no bus " + bus);
}

TEST(Busload, DefaultTopologyByHand) {
  const Topology t = Topology::default_fd();
  const std::vector<BusLoad> loads = worst_case_load(t);
  ASSERT_EQ(loads.size(), 3U);
  // can1 carries legs 3 and 4 and the IMU, at 1 kHz, FD 1/5 Mbit/s (µs per frame: 8 bytes 55.8,
  // 6 bytes 33 + 94/5 = 51.8, 4 bytes 33 + 74/5 = 47.8):
  const double us = 1e-6;
  const double expected = 2 * 1000 * 55.8 * us    // two leg commands
                          + 6 * 1000 * 55.8 * us  // six servo feedbacks
                          + 2 * 1000 * 47.8 * us  // two feet
                          + 1000 * 51.8 * us      // SYNC
                          + 100 * 47.8 * us       // e-stop budget (every 10 ticks)
                          + 3 * 250 * 55.8 * us   // IMU, three frames every 4 ticks
                          + 5 * 10 * 47.8 * us;   // heartbeats of fw, sim, servo3, servo4, imu
  EXPECT_NEAR(load_of(loads, "can1"), expected, 1e-12);
  for (const BusLoad& l : loads) {
    EXPECT_LE(l.load, 0.70) << l.bus.name;  // the design limit
    std::printf("[figure] default topology: %s %.1f%% worst case, %.0f frames/s\n", l.bus.name.c_str(), 100.0 * l.load, l.frames_per_s);
  }
}

TEST(Busload, ClassicPerLegByHand) {
  const std::vector<BusLoad> loads = worst_case_load(Topology::classic_per_leg());
  ASSERT_EQ(loads.size(), 6U);
  // can2: leg 3 and the IMU on classic 1 Mbit/s (bits per frame: 8 bytes 135, 6 bytes
  // 47 + 48 + 20 = 115, 4 bytes 95).
  const double bits = 1000 * 135.0 + 3 * 1000 * 135.0 + 1000 * 95.0 + 1000 * 115.0 + 100 * 95.0 + 3 * 250 * 135.0 + 4 * 10 * 95.0;
  EXPECT_NEAR(load_of(loads, "can2"), bits / 1e6, 1e-12);
  // A bus with one leg and nothing else is still above the 70% limit: at 1 kHz the protocol
  // needs CAN FD (the default) or more than six classic buses.
  EXPECT_NEAR(load_of(loads, "can1"), (1000 * 135.0 + 3 * 1000 * 135.0 + 1000 * 95.0 + 1000 * 115.0 + 100 * 95.0 + 3 * 10 * 95.0) / 1e6, 1e-12);
  EXPECT_GT(load_of(loads, "can1"), 0.70);
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

TEST(Topology, ReadsAJsonFileLikeTheBuiltIn) {
  std::string buses;
  const char* names[3] = {"\"servo1\", \"foot1\", \"servo2\", \"foot2\", \"host\"", "\"servo3\", \"foot3\", \"servo4\", \"foot4\", \"imu\"",
                          "\"servo5\", \"foot5\", \"servo6\", \"foot6\""};
  for (int b = 0; b < 3; ++b) {
    buses += std::string(b ? "," : "") + "{\"name\": \"can" + std::to_string(b) + "\", \"kind\": \"fd\", \"nominal_bps\": 1e6, \"data_bps\": 5e6, \"nodes\": [" +
             names[b] + "]}";
  }
  const auto p = write_temp("boogie-topology-test.json", "{\"rate_hz\": 1000, \"buses\": [" + buses + "]}");
  const std::vector<BusLoad> from_file = worst_case_load(load_topology(p.string()));
  const std::vector<BusLoad> built_in = worst_case_load(Topology::default_fd());
  ASSERT_EQ(from_file.size(), built_in.size());
  for (std::size_t i = 0; i < built_in.size(); ++i) EXPECT_DOUBLE_EQ(from_file[i].load, built_in[i].load);
  std::filesystem::remove(p);
}

TEST(Topology, RefusesWhatCannotBe) {
  const auto expect_error = [](const std::string& json, const std::string& words) {
    const auto p = write_temp("boogie-topology-bad.json", json);
    try {
      worst_case_load(load_topology(p.string()));
      ADD_FAILURE() << "accepted: " << json;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
    std::filesystem::remove(p);
  };
  expect_error("{\"buses\": [{\"name\": \"a\", \"nodes\": [\"servo9\"]}]}", "unknown node 'servo9'");
  expect_error("{\"buses\": [{\"name\": \"a\", \"kind\": \"flexray\", \"nodes\": []}]}", "kind must be classic or fd");
  expect_error("{\"buses\": [{\"name\": \"a\", \"nodes\": [\"servo1\"]}]}", "sits on 0 buses");
  expect_error("not json", "not JSON");
  expect_error("{\"buses\": [{\"name\": \"a\", \"nodes\": [\"fw\"]}]}", "sits on every bus");
  EXPECT_THROW(load_topology("/nonexistent/topology.json"), std::runtime_error);
}

// A malformed configuration is reported with its file, its line and the field, for a value out
// of range, a misspelt field, a value of the wrong type and a node that does not exist.
TEST(Topology, AnErrorNamesTheFileTheLineAndTheField) {
  const auto expect_error = [](const std::string& json, const std::string& where) {
    const auto p = write_temp("boogie-topology-lines.json", json);
    try {
      load_topology(p.string());
      ADD_FAILURE() << "accepted: " << json;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(p.string() + ":" + where, 0), 0U) << e.what();
    }
    std::filesystem::remove(p);
  };
  const std::string head = "{\n  \"rate_hz\": 1000,\n  \"buses\": [\n    {\"name\": \"a\", \"nodes\": [\"servo1\", \"foot1\"]},\n    {\n      \"name\": \"b\",\n";
  expect_error(head + "      \"nominal_bps\": 2e6,\n      \"nodes\": []\n    }\n  ]\n}\n",
               "7: buses[1].nominal_bps: must be in [10000, 1e+06], got 2e+06");
  expect_error(head + "      \"nominal_bsp\": 5e5,\n      \"nodes\": []\n    }\n  ]\n}\n", "7: buses[1].nominal_bsp: unknown field");
  expect_error(head + "      \"data_bps\": \"fast\",\n      \"nodes\": []\n    }\n  ]\n}\n", "7: buses[1].data_bps: must be a number");
  expect_error(head + "      \"nodes\": [\n        \"servo2\",\n        \"servo7\"\n      ]\n    }\n  ]\n}\n",
               "9: buses[1].nodes[1]: unknown node 'servo7'");
  expect_error("{\"rate_hz\": 0, \"buses\": []}", "1: rate_hz: must be in [1, 10000], got 0");
}

// load_topology reads the file and hands its text to load_topology_text (the fuzz target's entry,
// no file): the same topology and the same messages, headed by the name it is given.
TEST(Topology, TheTextReaderIsTheFileReader) {
  const std::string text = "{\n  \"rate_hz\": 500,\n  \"buses\": [\n    {\"name\": \"a\", \"kind\": \"classic\", \"nodes\": [\"servo1\"]}\n  ]\n}\n";
  const auto p = write_temp("boogie-topology-text.json", text);
  const Topology from_file = load_topology(p.string());
  const Topology from_text = load_topology_text(text, "mine.json");
  EXPECT_EQ(from_text.rate_hz, 500.0);
  ASSERT_EQ(from_text.buses.size(), 1U);
  EXPECT_EQ(from_text.buses[0].kind, BusKind::kClassic);
  EXPECT_EQ(from_text.buses[0].nodes, from_file.buses[0].nodes);
  std::filesystem::remove(p);
  const auto error_of = [](const std::string& json) {
    try {
      load_topology_text(json, "mine.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of("{\n  \"buses\": [\n    {\"name\": \"a\",\n     \"nodes\": [\"servo1\", \"servo9\"]}]}"),
            "mine.json:4: buses[0].nodes[1]: unknown node 'servo9'");
  EXPECT_EQ(error_of("{\"buses\": [1, 2").rfind("mine.json: not JSON (", 0), 0U);
}

}  // namespace
}  // namespace boogie::bus
