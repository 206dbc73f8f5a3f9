// `mpirun -np 3 boogie train`: rank 0 learns, ranks 1 and 2 collect the episodes. The run is the
// one `--threads 2` makes, to the last digit, also when a worker dies (SIGKILL) or stops
// answering. mpirun runs in a private network namespace (only its loopback, no route out), its
// ranks talking over shared memory.
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "boogie/train/policy.hpp"
#include "cli_runner.hpp"

namespace boogie::test {
namespace {

/// Ten episodes: the buffer's warm-up ends with the fifth, so the last round acts with an actor
/// that rank 0 updated and sent out again; after the tenth, two evaluation episodes (the default
/// preset evaluates every ten), also on the workers.
constexpr const char* kRun = "train --episodes 10 --seed 3";

/// `mpirun -np RANKS boogie ARGS`; with `recovery` (--enable-recovery) a rank may die without
/// ending the job, and mpirun's exit code is 0 whatever the ranks return (Open MPI 4.1).
CliResult mpirun(int ranks, const std::string& args, bool recovery = true) {
  std::string cmd = "unshare -n sh -c 'ip link set lo up && exec mpirun --oversubscribe ";
  if (recovery) cmd += "--enable-recovery ";
  if (::geteuid() == 0) cmd += "--allow-run-as-root ";  // CI's containers run as root
  cmd += "--mca btl self,vader -np " + std::to_string(ranks) + " " + BOOGIE_EXE + " " + args + "'";
  return run_shell(cmd);
}

/// Rank 0 ran its budget to the end: its closing line (printed only then, after the policy was
/// written), then the line of episodes by rank. Under --enable-recovery mpirun's exit code is 0
/// whatever the ranks return, so it tells nothing; this does.
void expect_learner_finished(const CliResult& r) {
  const std::size_t done = r.out.find("budget done after 10 episodes (");
  EXPECT_NE(done, std::string::npos) << r.out << r.err;
  EXPECT_NE(r.out.find("\n  episodes by rank:", done == std::string::npos ? 0 : done), std::string::npos) << r.out;
}

/// metrics.csv without its wall-clock column (the last).
std::string metrics_without_wall(const std::filesystem::path& csv) {
  std::istringstream in(slurp(csv));
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

void expect_same_run(const std::filesystem::path& dir, const std::filesystem::path& reference) {
  EXPECT_EQ(metrics_without_wall(dir / "metrics.csv"), metrics_without_wall(reference / "metrics.csv")) << dir;
  const train::Policy a = train::load_policy(dir / "policy.bin");
  const train::Policy b = train::load_policy(reference / "policy.bin");
  ASSERT_EQ(a.actor.sizes(), b.actor.sizes());
  for (std::size_t l = 0; l < a.actor.weights().size(); ++l) {
    EXPECT_TRUE(a.actor.weights()[l] == b.actor.weights()[l]) << dir << " layer " << l;
    EXPECT_TRUE(a.actor.biases()[l] == b.actor.biases()[l]) << dir << " layer " << l;
  }
}

TEST(TrainMpi, ThreeRanksTrainAsTwoThreadsAlsoWhenAWorkerDiesOrIsLate) {
  const auto dir = fresh_dir("train-mpi");
  const CliResult ref = run_boogie(std::string(kRun) + " --threads 2 --out " + (dir / "threads").string());
  ASSERT_EQ(ref.exit_code, 0) << ref.err;

  const CliResult ok = mpirun(3, std::string(kRun) + " --out " + (dir / "mpi").string());
  expect_learner_finished(ok);
  expect_same_run(dir / "mpi", dir / "threads");
  // Each round's two episodes go to the two idle workers.
  EXPECT_NE(ok.out.find("episodes by rank: 1: 6 (0 late, 0 superseded); 2: 6 (0 late, 0 superseded); 0 (the learner): 0"), std::string::npos) << ok.out;
  EXPECT_NE(slurp(dir / "mpi" / "policy.bin").find("(under mpirun, 2 worker ranks)"), std::string::npos);

  // Rank 2 kills itself when handed its fifth episode (the last round's second): rank 1 takes it
  // over once it is late, and the two evaluation episodes after it.
  const CliResult dead = mpirun(3, std::string(kRun) + " --worker-fault 2:exit@5 --out " + (dir / "dead").string());
  expect_learner_finished(dead);
  expect_same_run(dir / "dead", dir / "threads");
  EXPECT_NE(dead.out.find("1: 8 (0 late, 0 superseded); 2: 4 (1 late, 0 superseded); 0 (the learner): 0"), std::string::npos) << dead.out;

  // Rank 1 holds its fifth episode back for ten minutes: rank 2 runs it as well, and the job ends
  // without waiting for rank 1 (which stops when told to).
  const CliResult late = mpirun(3, std::string(kRun) + " --worker-fault 1:delay=600@5 --out " + (dir / "late").string());
  expect_learner_finished(late);
  expect_same_run(dir / "late", dir / "threads");
  EXPECT_NE(late.out.find("1: 4 (1 late, 0 superseded); 2: 8 (0 late, 0 superseded); 0 (the learner): 0"), std::string::npos) << late.out;

  // A fault that names no rank's fault is refused in one line.
  const CliResult bad = run_boogie(std::string(kRun) + " --worker-fault 2:explode --out " + (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.err, "boogie: error: --worker-fault: worker fault '2:explode' is not RANK:exit@N or RANK:delay=SECONDS[@N]\n");

  // Under mpirun the ranks are the workers: --threads is refused, and the workers are released.
  const CliResult refused = mpirun(3, std::string(kRun) + " --threads 2 --out " + (dir / "refused").string(), false);
  EXPECT_EQ(refused.exit_code, 1) << refused.err;
  EXPECT_NE(refused.err.find("error: under mpirun each worker rank collects one episode at a time: leave --threads out"), std::string::npos)
      << refused.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "refused" / "checkpoint.bin"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace boogie::test
