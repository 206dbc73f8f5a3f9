// `boogie busload`: the verdict, the exit code and bad input.
#include <gtest/gtest.h>

#include "cli_runner.hpp"

namespace boogie::test {
namespace {

TEST(BusloadCli, TheDefaultTopologyIsWithinSeventyPercent) {
  const CliResult r = run_boogie("busload --detail");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* bus : {"can0", "can1", "can2"}) EXPECT_NE(r.out.find(bus), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("servo feedback"), std::string::npos);
  EXPECT_NE(r.out.find("every bus within it"), std::string::npos);
}

TEST(BusloadCli, AnOverloadedTopologyExitsThree) {
  const CliResult r = run_boogie("busload --topology classic-per-leg");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.out.find("OVER"), std::string::npos) << r.out;
  const CliResult json = run_boogie("busload --json --max-load 100");
  EXPECT_EQ(json.exit_code, 0);
  EXPECT_NE(json.out.find("\"worst_case_load\""), std::string::npos) << json.out;
}

TEST(BusloadCli, BadInputIsOneLine) {
  for (const char* args : {"busload --topology /nonexistent.json", "busload --max-load 0", "busload --max-load many"}) {
    const CliResult r = run_boogie(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

}  // namespace
}  // namespace boogie::test
