#include "boogie/train/mpi_rollouts.hpp"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <list>
#include <optional>
#include <stdexcept>
#include <thread>

#include "boogie/train/binary_io.hpp"

namespace boogie::train {

namespace {

constexpr char kMagic[9] = "BOOGIEMP";
constexpr std::uint32_t kVersion = 1;
enum Tag : int { kConfig = 1, kActor, kTask, kResult, kStop, kBye, kFinish };

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// How long a process with nothing to do waits before it looks for messages again: short beside an
/// episode (about a second), long enough that idle ranks leave the cores to the busy ones (an MPI
/// blocking receive would spin).
void idle_wait() { std::this_thread::sleep_for(std::chrono::milliseconds(1)); }

struct Message {
  int source = 0;
  int tag = 0;
  std::string bytes;
};

/// The next message from `source` with `tag` (MPI_ANY_TAG: any), if one has arrived. The learner
/// asks each worker in turn rather than MPI_ANY_SOURCE: the fault tolerance of wildcard receives
/// after a rank has died is left to the MPI implementation (MPI 4.0 leaves it undefined), and a
/// wildcard-probing learner once stopped seeing results after a worker was killed.
std::optional<Message> receive(int source, int tag = MPI_ANY_TAG) {
  int flag = 0;
  MPI_Status status;
  if (MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &status) != MPI_SUCCESS || flag == 0) return std::nullopt;
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  Message m{status.MPI_SOURCE, status.MPI_TAG, std::string(static_cast<std::size_t>(count), '\0')};
  if (MPI_Recv(m.bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE) != MPI_SUCCESS) return std::nullopt;
  return m;
}

BinaryReader reader_of(Message& m) {
  return BinaryReader::from_bytes(std::move(m.bytes), kMagic, kVersion, "MPI message " + std::to_string(m.tag) + " from rank " + std::to_string(m.source));
}

/// Sends that nobody waits for: each buffer is kept until MPI says its send is complete. A send to
/// a dead rank may never complete; it stays here until the process ends.
class Outbox {
 public:
  /// False if MPI refused the send (the rank is gone).
  bool post(int dest, int tag, std::string bytes) {
    pending_.push_back({std::move(bytes), MPI_REQUEST_NULL, dest});
    Pending& p = pending_.back();
    if (MPI_Isend(p.bytes.data(), static_cast<int>(p.bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD, &p.request) != MPI_SUCCESS) {
      pending_.pop_back();
      return false;
    }
    return true;
  }
  void reap() {
    for (auto it = pending_.begin(); it != pending_.end();) {
      int done = 0;
      if (MPI_Test(&it->request, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) done = 1;  // failed: nothing more will happen
      it = done != 0 ? pending_.erase(it) : std::next(it);
    }
  }
  bool empty() const { return pending_.empty(); }

 private:
  struct Pending {
    std::string bytes;
    MPI_Request request;
    int dest;
  };
  std::list<Pending> pending_;  // a list: the buffers must not move while MPI reads them
};

std::string encode_collected(std::uint64_t id, const Collected& c) {
  BinaryWriter w(kMagic, kVersion);
  w.put<std::uint64_t>(id);
  w.put<std::int32_t>(c.steps);
  w.put(c.total_reward);
  w.put(c.thesis_reward);
  w.put<std::uint8_t>(c.progress ? 1 : 0);
  w.put(c.progress.value_or(0.0));
  w.put<std::uint8_t>(c.fell ? 1 : 0);
  const auto flat = [](const std::vector<std::vector<double>>& rows) {
    std::vector<double> v;
    for (const auto& r : rows) v.insert(v.end(), r.begin(), r.end());
    return v;
  };
  w.put<std::uint64_t>(c.obs.size());
  w.put_vector(flat(c.obs));
  w.put_vector(flat(c.action));
  w.put_vector(flat(c.next_obs));
  w.put_vector(c.reward);
  std::vector<std::uint8_t> terminal(c.terminal.begin(), c.terminal.end());
  w.put_vector(terminal);
  return w.finish();
}

Collected decode_collected(BinaryReader& r) {
  Collected c;
  c.steps = r.get<std::int32_t>();
  c.total_reward = r.get<double>();
  c.thesis_reward = r.get<double>();
  const bool has_progress = r.get<std::uint8_t>() != 0;
  const double progress = r.get<double>();
  if (has_progress) c.progress = progress;
  c.fell = r.get<std::uint8_t>() != 0;
  const auto rows = r.get<std::uint64_t>();
  const auto unflat = [&](std::vector<std::vector<double>>& out) {
    const std::vector<double> v = r.get_vector<double>();
    if (rows == 0 ? !v.empty() : v.size() % rows != 0) r.fail("has transitions of uneven width");
    const std::size_t width = rows == 0 ? 0 : v.size() / rows;
    for (std::size_t i = 0; i < rows; ++i) out.emplace_back(v.begin() + static_cast<std::ptrdiff_t>(i * width), v.begin() + static_cast<std::ptrdiff_t>((i + 1) * width));
  };
  unflat(c.obs);
  unflat(c.action);
  unflat(c.next_obs);
  c.reward = r.get_vector<double>();
  const std::vector<std::uint8_t> terminal = r.get_vector<std::uint8_t>();
  c.terminal.assign(terminal.begin(), terminal.end());
  if (c.reward.size() != rows || c.terminal.size() != rows) r.fail("has transitions of uneven length");
  return c;
}

}  // namespace

bool launched_by_mpirun() { return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr; }

MpiSession::MpiSession() {
  if (MPI_Init(nullptr, nullptr) != MPI_SUCCESS) throw std::runtime_error("MPI_Init failed");
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (finalize_) {
    MPI_Finalize();
    return;
  }
  std::fflush(nullptr);
  std::_Exit(0);
}

WorkerFault parse_worker_fault(const std::string& text) {
  WorkerFault f;
  const auto colon = text.find(':');
  const auto bad = [&] { return std::invalid_argument("worker fault '" + text + "' is not RANK:exit@N or RANK:delay=SECONDS[@N]"); };
  if (colon == std::string::npos) throw bad();
  try {
    std::size_t used = 0;
    f.rank = std::stoi(text.substr(0, colon), &used);
    if (used != colon || f.rank < 1) throw bad();
    const std::string what = text.substr(colon + 1);
    if (what.rfind("exit@", 0) == 0) {
      f.exit_at_task = std::stoi(what.substr(5), &used);
      if (used != what.size() - 5 || f.exit_at_task < 1) throw bad();
    } else if (what.rfind("delay=", 0) == 0) {
      const std::string value = what.substr(6, what.find('@') == std::string::npos ? std::string::npos : what.find('@') - 6);
      f.delay_s = std::stod(value, &used);
      if (used != value.size() || !(f.delay_s >= 0.0 && f.delay_s <= 3600.0)) throw bad();
      if (value.size() + 6 < what.size()) {
        const std::string from = what.substr(value.size() + 7);
        f.delay_from_task = std::stoi(from, &used);
        if (used != from.size() || f.delay_from_task < 1) throw bad();
      }
    } else {
      throw bad();
    }
  } catch (const std::logic_error&) {  // stoi/stod's invalid_argument and out_of_range
    throw bad();
  }
  return f;
}

struct MpiRollouts::Impl {
  struct Worker {
    int rank = 0;
    bool alive = true;
    bool configured = false;
    bool said_bye = false;
    std::uint64_t actor_version = 0;  // last sent
    std::optional<std::uint64_t> task;  // the id it is running
    Clock::time_point since;
    WorkerStats stats;
  };
  struct TaskState {
    std::optional<Collected> result;
    bool started = false;  // handed to a worker at least once
    Clock::time_point last_assigned;
  };

  MpiSession* session = nullptr;
  TrainPreset preset;
  bool configured = false;
  double late_after_s;
  std::vector<Worker> workers;
  Outbox outbox;
  std::uint64_t round = 0;
  std::string actor_bytes;
  std::vector<EpisodeTask> tasks;
  std::vector<TaskState> states;
  int remaining = 0;
  std::vector<double> took_s;  // the counted results' times, the last 25
  std::unique_ptr<env::Env> local_env;  // for a late task no worker can take
  int run_here = 0;
  bool stopped = false;

  static std::uint64_t id_of(std::uint64_t round, std::size_t index) { return round << 32 | index; }

  /// Three times the median time of the results that counted: a late worker's own times do not
  /// raise it (its copies lose the race), and an episode cut short by a fall does not lower it much.
  double late_s() const {
    if (late_after_s > 0.0) return late_after_s;
    if (took_s.empty()) return 30.0;
    std::vector<double> t = took_s;
    std::nth_element(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(t.size() / 2), t.end());
    return 3.0 * t[t.size() / 2];
  }

  void post(Worker& w, int tag, std::string bytes) {
    if (!outbox.post(w.rank, tag, std::move(bytes))) w.alive = false;
  }

  void assign(Worker& w, std::size_t index) {
    if (!w.configured) {
      BinaryWriter c(kMagic, kVersion);
      c.put_string(preset.name);
      c.put<std::uint8_t>(static_cast<std::uint8_t>(preset.agent.algo));
      c.put_string(training_terrain(preset.env));  // the training world
      c.put_string(env::sim_to_real_spec(preset.env.sim_to_real));
      c.put_string(plant::physics_name(preset.env.walk.plant.physics));
      post(w, kConfig, c.finish());
      w.configured = true;
    }
    if (w.actor_version != round) {
      post(w, kActor, actor_bytes);
      w.actor_version = round;
    }
    BinaryWriter t(kMagic, kVersion);
    t.put<std::uint64_t>(id_of(round, index));  // its round is the actor's version
    t.put<std::uint8_t>(tasks[index].explore ? 1 : 0);
    t.put<std::uint64_t>(tasks[index].seed);
    t.put<std::int32_t>(tasks[index].terrain_level);
    post(w, kTask, t.finish());
    w.task = id_of(round, index);
    w.since = Clock::now();
    states[index].started = true;
    states[index].last_assigned = w.since;
  }

  Worker* worker_of(int rank) {
    for (Worker& w : workers) {
      if (w.rank == rank) return &w;
    }
    return nullptr;
  }

  void handle(Message m) {
    Worker* w = worker_of(m.source);
    if (w == nullptr) return;
    if (m.tag == kBye) {
      w->said_bye = true;
      return;
    }
    if (m.tag != kResult) return;
    BinaryReader r = reader_of(m);
    const auto id = r.get<std::uint64_t>();
    const double took = seconds_since(w->since);
    w->task.reset();
    const std::size_t index = id & 0xFFFFFFFFULL;
    if ((id >> 32) != round || index >= states.size() || states[index].result) {
      w->stats.superseded += 1;
      return;
    }
    states[index].result = decode_collected(r);
    remaining -= 1;
    w->stats.results += 1;
    if (took_s.size() == 25) took_s.erase(took_s.begin());
    took_s.push_back(took);
  }

  /// Handles every message that has arrived; false if none had.
  bool receive_all() {
    bool any = false;
    for (Worker& w : workers) {
      while (std::optional<Message> msg = receive(w.rank)) {
        handle(std::move(*msg));
        any = true;
      }
    }
    return any;
  }

  /// A task out for longer than the late time that `w` does not hold, the longest out first.
  std::optional<std::size_t> late_task(const Worker* w) {
    std::optional<std::size_t> best;
    for (std::size_t i = 0; i < states.size(); ++i) {
      if (states[i].result || !states[i].started || seconds_since(states[i].last_assigned) < late_s()) continue;
      if (w != nullptr && w->task == id_of(round, i)) continue;
      if (!best || states[i].last_assigned < states[*best].last_assigned) best = i;
    }
    return best;
  }

  void mark_late_holders(std::size_t index) {
    for (Worker& w : workers) {
      if (w.task == id_of(round, index)) w.stats.late += 1;
    }
  }
};

MpiRollouts::MpiRollouts(MpiSession& mpi, double late_after_s) : impl_(std::make_unique<Impl>()) {
  if (mpi.rank() != 0) throw std::logic_error("MpiRollouts runs on rank 0");
  if (mpi.size() < 2) throw std::invalid_argument("MPI rollouts need at least one worker rank");
  impl_->session = &mpi;
  impl_->late_after_s = late_after_s;
  for (int r = 1; r < mpi.size(); ++r) {
    impl_->workers.push_back({});
    impl_->workers.back().rank = r;
    impl_->workers.back().stats.rank = r;
  }
}

MpiRollouts::~MpiRollouts() { stop(); }

void MpiRollouts::use_preset(const TrainPreset& preset) {
  if (preset.name != "thesis" && preset.name != "default") throw std::invalid_argument("MPI workers build a named preset, not '" + preset.name + "'");
  impl_->preset = train_preset(preset.name, preset.agent.algo);
  impl_->preset.env.walk.plant.terrain = preset.env.walk.plant.terrain;  // the run's world
  impl_->preset.env.curriculum = preset.env.curriculum;
  impl_->preset.env.sim_to_real = preset.env.sim_to_real;
  impl_->preset.env.walk.plant.physics = preset.env.walk.plant.physics;
  impl_->configured = true;
}

int MpiRollouts::width() const { return static_cast<int>(impl_->workers.size()); }

std::vector<Collected> MpiRollouts::run(const Mlp& actor, const std::vector<EpisodeTask>& tasks, const std::function<bool()>& update) {
  Impl& m = *impl_;
  if (!m.configured) throw std::logic_error("MpiRollouts::run before use_preset");
  m.round += 1;
  BinaryWriter a(kMagic, kVersion);
  a.put<std::uint64_t>(m.round);
  a.put_mlp(actor);
  m.actor_bytes = a.finish();
  m.tasks = tasks;
  m.states.assign(tasks.size(), {});
  m.remaining = static_cast<int>(tasks.size());
  std::size_t next = 0;
  bool updating = true;
  while (m.remaining > 0 || updating) {
    const bool progress = m.receive_all();
    bool someone_idle = false;
    for (Impl::Worker& w : m.workers) {
      if (!w.alive || w.task) continue;
      if (next < tasks.size()) {
        m.assign(w, next++);
      } else if (const std::optional<std::size_t> late = m.late_task(&w)) {
        m.mark_late_holders(*late);
        m.assign(w, *late);
      } else {
        someone_idle = true;
      }
    }
    m.outbox.reap();
    if (updating) {
      updating = update();
      continue;
    }
    if (progress || m.remaining == 0) continue;
    const std::optional<std::size_t> late = someone_idle ? std::nullopt : m.late_task(nullptr);
    if (late) {  // every worker busy or gone and a task late: the learner runs it
      m.mark_late_holders(*late);
      if (!m.local_env) m.local_env = std::make_unique<env::Env>(m.preset.env);
      m.states[*late].result = collect_episode(*m.local_env, actor, m.preset.agent, tasks[*late]);
      m.remaining -= 1;
      m.run_here += 1;
    } else {
      idle_wait();
    }
  }
  std::vector<Collected> out;
  out.reserve(tasks.size());
  for (Impl::TaskState& s : m.states) out.push_back(std::move(*s.result));
  return out;
}

void MpiRollouts::stop() {
  Impl& m = *impl_;
  if (m.stopped) return;
  m.stopped = true;
  for (Impl::Worker& w : m.workers) {
    if (w.alive) m.post(w, kStop, {});
  }
  // A worker still in an episode answers after it; one silent for the late time is not waited for.
  const auto t0 = Clock::now();
  for (;;) {
    m.receive_all();
    m.outbox.reap();
    bool all = true;
    for (const Impl::Worker& w : m.workers) all = all && (!w.alive || w.said_bye);
    if (all || seconds_since(t0) > m.late_s()) break;
    idle_wait();
  }
  bool everyone = true;
  for (const Impl::Worker& w : m.workers) everyone = everyone && w.said_bye;
  for (Impl::Worker& w : m.workers) {
    if (w.said_bye) m.post(w, kFinish, std::string(1, everyone ? '\1' : '\0'));
  }
  while (m.outbox.reap(), !m.outbox.empty() && seconds_since(t0) < 2.0 * m.late_s() + 1.0) idle_wait();
  if (!everyone) m.session->without_finalize();
}

std::vector<WorkerStats> MpiRollouts::stats() const {
  std::vector<WorkerStats> s;
  for (const Impl::Worker& w : impl_->workers) s.push_back(w.stats);
  return s;
}

int MpiRollouts::episodes_run_here() const { return impl_->run_here; }

void run_mpi_worker(MpiSession& mpi, const WorkerFault& fault) {
  const auto stop_said = [] {
    int stop = 0;
    MPI_Iprobe(0, kStop, MPI_COMM_WORLD, &stop, MPI_STATUS_IGNORE);
    return stop != 0;
  };
  const bool mine = fault.rank == mpi.rank();
  std::optional<TrainPreset> preset;
  std::unique_ptr<env::Env> env;
  Mlp actor;
  std::uint64_t actor_version = 0;
  int tasks_seen = 0;
  Outbox outbox;
  for (;;) {
    std::optional<Message> msg = receive(0);
    if (!msg) {
      idle_wait();
      continue;
    }
    if (msg->tag == kStop) break;
    BinaryReader r = reader_of(*msg);
    if (msg->tag == kConfig) {
      const std::string name = r.get_string();
      const auto algo = static_cast<Algo>(r.get<std::uint8_t>());
      preset = train_preset(name, algo);
      if (!set_training_terrain(preset->env, r.get_string())) r.fail("names a bad terrain");
      preset->env.sim_to_real = env::parse_sim_to_real(r.get_string());
      if (!plant::parse_physics(r.get_string(), preset->env.walk.plant.physics)) r.fail("names an unknown physics engine");
      env = std::make_unique<env::Env>(preset->env);
    } else if (msg->tag == kActor) {
      actor_version = r.get<std::uint64_t>();
      actor = r.get_mlp();
    } else if (msg->tag == kTask) {
      const auto id = r.get<std::uint64_t>();
      EpisodeTask task;
      task.explore = r.get<std::uint8_t>() != 0;
      task.seed = r.get<std::uint64_t>();
      task.terrain_level = r.get<std::int32_t>();
      if (!env || (id >> 32) != actor_version) r.fail("names an actor or a preset this rank was not sent");
      tasks_seen += 1;
      if (mine && fault.exit_at_task == tasks_seen) std::raise(SIGKILL);  // a crashed worker, as far as anyone can tell
      const Collected c = collect_episode(*env, actor, preset->agent, task);
      const auto done = Clock::now();
      const double delay_s = mine && tasks_seen >= fault.delay_from_task ? fault.delay_s : 0.0;
      while (seconds_since(done) < delay_s && !stop_said()) idle_wait();
      if (stop_said()) break;
      outbox.post(0, kResult, encode_collected(id, c));
      // Rank 0 receives it when it next looks; if it says stop first, the result no longer matters.
      while (outbox.reap(), !outbox.empty() && !stop_said()) idle_wait();
    }
  }
  MPI_Send(nullptr, 0, MPI_BYTE, 0, kBye, MPI_COMM_WORLD);
  // Whether every worker said goodbye too (else MPI_Finalize could wait for a dead one for ever).
  for (;;) {
    if (std::optional<Message> finish = receive(0, kFinish)) {
      if (finish->bytes != std::string(1, '\1')) mpi.without_finalize();
      return;
    }
    idle_wait();
  }
}

}  // namespace boogie::train
