// Training across processes and machines with MPI (Open MPI from Debian):
// `mpirun --enable-recovery -np N boogie train ...`. Rank 0 is the learner: it runs the trainer,
// whose rounds' episodes go to ranks 1..N-1 (MpiRollouts); those run run_mpi_worker(), which
// collects episodes with the actor rank 0 sends them until it says stop.
//
// A late or dead worker does not stop training: rank 0 never blocks on one worker and never uses
// a collective. It only probes and receives what has arrived, and sends without waiting. A task
// still out after the late time goes to the next idle worker as well, and the first result to
// arrive counts (the copies are equal: an episode depends on its task and actor alone). When no
// worker is left to take a late task, rank 0 runs it itself. Without --enable-recovery, mpirun
// ends the whole job when one rank dies (docs/ARCHITECTURE.md, "Training across machines").
//
// Messages are the training files' binary layout (binary_io.hpp) under one magic, a tag each:
// CONFIG (preset and algorithm), ACTOR (a version: the round, and the network), TASK (an id: the
// round and the task's index, and the episode's task), RESULT (the id and the Collected), STOP, BYE, and FINISH (whether
// to call MPI_Finalize: only if every worker said goodbye, see MpiSession::without_finalize).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "boogie/train/rollouts.hpp"
#include "boogie/train/trainer.hpp"

namespace boogie::train {

/// True in a process that mpirun started (Open MPI's environment says so); MPI is initialised
/// only then, so that `boogie train` alone never needs an MPI runtime.
bool launched_by_mpirun();

/// MPI_Init on construction (errors returned, not fatal, on MPI_COMM_WORLD), MPI_Finalize on
/// destruction. One per process.
class MpiSession {
 public:
  MpiSession();
  /// MPI_Finalize; or, after without_finalize(), the process ends here with exit code 0, its
  /// standard streams flushed.
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// MPI_Finalize waits for every rank (Open MPI 4.1's fence), and with a rank dead it can wait
  /// for ever: the ranks left end without it (mpirun --enable-recovery takes that quietly).
  void without_finalize() { finalize_ = false; }

 private:
  int rank_ = 0;
  int size_ = 1;
  bool finalize_ = true;
};

/// A fault a worker rank plays, for testing the learner's tolerance: exit (SIGKILL itself) when
/// handed its task number `exit_at_task` (from 1; 0: never), or hold each result back `delay_s`
/// from its task number `delay_from_task` on.
struct WorkerFault {
  int rank = 0;  ///< 0: none
  int exit_at_task = 0;
  double delay_s = 0.0;
  int delay_from_task = 1;
};
/// "RANK:exit@N" or "RANK:delay=S[@N]"; throws std::invalid_argument naming the fault otherwise.
WorkerFault parse_worker_fault(const std::string& text);

/// How a worker rank's episodes went, as the learner saw them.
struct WorkerStats {
  int rank = 0;
  int results = 0;     ///< results that counted
  int superseded = 0;  ///< results that came after another rank's copy
  int late = 0;        ///< tasks of this rank handed to another as well
};

/// Rank 0's rollouts: one episode at a time on each of the other ranks.
class MpiRollouts final : public Rollouts {
 public:
  /// `late_after_s` 0: a task is late after three times the median time of the last 25 results
  /// (30 s before the first). Made before anything can fail on rank 0: its destructor releases the
  /// workers whatever happens.
  explicit MpiRollouts(MpiSession& mpi, double late_after_s = 0.0);
  ~MpiRollouts() override;
  /// The named preset ("thesis" or "default") and algorithm the workers build; before run().
  void use_preset(const TrainPreset& preset);
  int width() const override;
  std::vector<Collected> run(const Mlp& actor, const std::vector<EpisodeTask>& tasks, const std::function<bool()>& update) override;
  /// Tells every worker to stop and collects their goodbyes (a rank silent for the late time is
  /// not waited for); if one is missing, no rank calls MPI_Finalize. The destructor does it if
  /// nobody did.
  void stop();
  std::vector<WorkerStats> stats() const;
  int episodes_run_here() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A worker rank's life: episodes as rank 0 asks, until it says stop. `fault` applies if it
/// names this rank.
void run_mpi_worker(MpiSession& mpi, const WorkerFault& fault);

}  // namespace boogie::train
