// Outputs appear whole or not at all.
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "boogie/io/atomic_file.hpp"
#include "cli_runner.hpp"

namespace boogie::io {
namespace {

using test::count_entries;
using test::slurp;

TEST(AtomicFile, TheOldContentSurvivesUntilCommit) {
  const auto dir = test::fresh_dir("atomic");
  const auto path = dir / "out.txt";
  { std::ofstream(path) << "old"; }
  {
    AtomicFile f(path);
    f.write("new");
    EXPECT_EQ(slurp(path), "old");
    f.commit();
  }
  EXPECT_EQ(slurp(path), "new");
  {
    AtomicFile f(path);
    f.write("abandoned");
  }  // destroyed without commit: as if the writer had failed
  EXPECT_EQ(slurp(path), "new");
  EXPECT_EQ(count_entries(dir), 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, AnUnwritablePathFailsAtOnceWithItsName) {
  try {
    AtomicFile f("/nonexistent-dir/out.txt");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/out.txt"), std::string::npos);
  }
}

}  // namespace
}  // namespace boogie::io
