// The training's worker threads (episodes collected in parallel, the evaluation's pool): a run on
// two threads repeats itself exactly; the debug-tsan preset runs this under ThreadSanitizer.
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "boogie/train/trainer.hpp"

namespace boogie::train {
namespace {

std::vector<EpisodeRecord> train_on_two_threads(const std::string& tag) {
  TrainPreset p = train_preset("default", Algo::kDdpg);
  p.env.steps = 6;  // 0.3 s episodes: the threads are under test, not the learning
  p.agent.warmup_steps = 12;  // and a few updates between the rounds
  p.eval_every = 2;
  p.eval_episodes = 2;
  p.stop_window = 0;
  const auto dir = std::filesystem::temp_directory_path() / ("boogie-workers-" + tag + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Trainer t(p, Algo::kDdpg, 2, 5, 6);
  const std::atomic<bool> stop{false};
  EXPECT_EQ(t.run(dir, stop, {}, 100), Trainer::End::kBudget);
  std::filesystem::remove_all(dir);
  return t.history();
}

TEST(TrainerWorkers, TwoThreadsRepeatTheRunExactly) {
  const std::vector<EpisodeRecord> a = train_on_two_threads("a");
  const std::vector<EpisodeRecord> b = train_on_two_threads("b");
  ASSERT_EQ(a.size(), 6U);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].reward, b[i].reward) << i;
    ASSERT_EQ(a[i].eval_reward.has_value(), b[i].eval_reward.has_value()) << i;
    if (a[i].eval_reward) {
      EXPECT_EQ(*a[i].eval_reward, *b[i].eval_reward) << i;
    }
  }
  EXPECT_TRUE(a[1].eval_reward.has_value());  // the evaluation's pool ran
}

}  // namespace
}  // namespace boogie::train
