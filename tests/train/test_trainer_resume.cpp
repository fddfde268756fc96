// The trainer's resume: a run stopped and resumed (even after a kill that lost its newest
// checkpoint) ends with the same weights as a run straight through, and its log holds every
// logged step once; --resume without a checkpoint says it starts fresh and drops the old rows.
// And --init: parts its model lacks join at their start values, at their own learning rate; and
// the update schedule: gradients of several pairs accumulated into one step, the rate annealed.
#include <gtest/gtest.h>

#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/model/config.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/nn/checkpoint.hpp"
#include "trafficloc/nn/model_file.hpp"
#include "trafficloc/train/trainer.hpp"
#include "train_fixture.hpp"

namespace trafficloc::train {
namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// step -> how many rows log.csv has for it
std::map<long long, int> logged_steps(const fs::path& run) {
  std::ifstream f(run / "log.csv");
  std::map<long long, int> rows;
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line))
    if (!line.empty()) ++rows[std::stoll(line.substr(0, line.find(',')))];
  return rows;
}

TrainOptions tiny_run(const fs::path& out) {
  TrainOptions o;
  o.data = test::small_dataset();
  o.out = out.string();
  o.model = test::tiny_config();
  o.epochs = 1;
  o.images_per_tile = 6;  // 9 tiles x 6: more than 40 steps
  o.max_intersections = 1;
  o.checkpoint_every = 20;
  o.quiet = true;
  return o;
}

// train(o) must throw, and its message must name each of `named`; `accepted` says what a
// run that did not throw wrongly accepted.
void expect_refused(const TrainOptions& o, Backend& be, const std::vector<std::string>& named,
                    const std::string& accepted) {
  try {
    train(o, be);
    ADD_FAILURE() << accepted;
  } catch (const Error& e) {
    for (const std::string& n : named) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

// The path of an empty folder under the temporary directory, unique to this process; whatever
// an earlier run left there is removed (the test creates the folder or lets train() do it).
fs::path fresh_folder(const std::string& name) {
  const fs::path root = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(root);
  return root;
}

// A fresh folder under the temporary directory holding plain.model: the tiny config's weights
// without the optional parts (fine context, refine blocks).
fs::path fresh_folder_with_plain_model(const std::string& name, Backend& be) {
  const fs::path root = fresh_folder(name);
  fs::create_directories(root);
  const model::TrafficLocNet plain(nn::Scope::root(be, 4), test::tiny_config());
  model::save_model(plain, (root / "plain.model").string(), false);
  return root;
}

TEST(TrainerResume, OtherSettingsThanTheRunsAreRefused) {
  const fs::path root = fresh_folder("trafficloc_resume_settings");
  cpu::CpuBackend be(1);
  TrainOptions o = tiny_run(root);
  o.max_steps = 2;
  EXPECT_FALSE(train(o, be).finished);
  o.resume = true;
  o.lr *= 2;
  expect_refused(o, be, {"lr"}, "a resume with another learning rate was accepted");
  o.lr /= 2;
  o.epochs = 3;  // more epochs: the run goes on longer, allowed
  o.max_steps = 1;
  EXPECT_NO_THROW(train(o, be));
  fs::remove_all(root);
}

TEST(TrainerResume, KilledAndResumedRunEqualsAStraightRunAndLogsEachStepOnce) {
  const fs::path root = fresh_folder("trafficloc_resume");
  cpu::CpuBackend be(1);
  const TrainReport straight = train(tiny_run(root / "straight"), be);
  ASSERT_TRUE(straight.finished);
  ASSERT_GE(straight.steps, 41);

  // Stop at step 20 (a checkpoint), keep a copy of it, train on to step 45 (checkpoints at 40
  // and 45, a log row at 40), then put the step-20 checkpoint back: a run killed after logging
  // step 40 whose newest surviving checkpoint is step 20.
  TrainOptions o = tiny_run(root / "killed");
  o.max_steps = 20;
  EXPECT_FALSE(train(o, be).finished);
  fs::copy_file(root / "killed" / "last.ckpt", root / "step20.ckpt");
  o.resume = true;
  o.max_steps = 25;
  EXPECT_FALSE(train(o, be).finished);
  EXPECT_EQ(logged_steps(root / "killed").count(40), 1u);
  fs::copy_file(root / "step20.ckpt", root / "killed" / "last.ckpt", fs::copy_options::overwrite_existing);
  o.max_steps = 0;
  const TrainReport resumed = train(o, be);
  ASSERT_TRUE(resumed.finished);
  EXPECT_EQ(resumed.steps, straight.steps);

  EXPECT_EQ(read_all(root / "killed" / "epoch_1.model"), read_all(root / "straight" / "epoch_1.model"))
      << "the resumed run's weights differ from the straight run's";
  const auto rows = logged_steps(root / "killed");
  EXPECT_EQ(rows, logged_steps(root / "straight"));
  for (const auto& [step, n] : rows) EXPECT_EQ(n, 1) << "step " << step << " logged " << n << " times";
  fs::remove_all(root);
}

TEST(TrainerResume, WithoutACheckpointItStartsFreshAndDropsTheOldRows) {
  const fs::path root = fresh_folder("trafficloc_fresh");
  fs::create_directories(root / "run");
  // A run killed before its first checkpoint: a log with rows, no last.ckpt.
  std::ofstream(root / "run" / "log.csv") << "step,epoch,lr\n20,0,0.0005\n";
  TrainOptions o = tiny_run(root / "run");
  o.resume = true;
  o.max_steps = 20;
  testing::internal::CaptureStdout();
  o.quiet = false;
  train(o, *std::make_unique<cpu::CpuBackend>(1));
  const std::string said = testing::internal::GetCapturedStdout();
  EXPECT_NE(said.find("no checkpoint"), std::string::npos) << said;
  EXPECT_NE(said.find("starting fresh"), std::string::npos) << said;
  const auto rows = logged_steps(root / "run");
  ASSERT_EQ(rows.count(20), 1u);
  EXPECT_EQ(rows.at(20), 1);
  fs::remove_all(root);
}

// A resumed run trains on the intersections it started with: one missing from the (regenerated)
// dataset is an error that names it, not a run on other pairs.
TEST(TrainerResume, AMissingIntersectionOfTheRunIsNamed) {
  const fs::path root = fresh_folder("trafficloc_missing");
  fs::create_directories(root / "run");
  TrainOptions o = tiny_run(root / "run");
  cpu::CpuBackend be(1);
  model::TrafficLocNet net(nn::Scope::root(be, 1), o.model);
  nn::Adam adam(net.parameters(), {});
  nn::save_checkpoint(
      (root / "run" / "last.ckpt").string(), net, adam, model::to_json(o.model),
      R"({"epoch": 0, "step": 0, "index_in_epoch": 0, "intersections": ["old_town_02", "old_town_77"]})");
  o.resume = true;
  expect_refused(o, be, {"old_town_77"}, "resumed without one of its intersections");
  fs::remove_all(root);
}

}  // namespace
}  // namespace trafficloc::train

namespace trafficloc::train {
namespace {

// --init from a model without the fine context into a run with it: the new head starts at its
// own (zero) values; the other way round is refused, since the run would drop a trained head.
TEST(TrainerInit, AModelWithoutTheFineContextStartsARunWithIt) {
  cpu::CpuBackend be(1);
  const fs::path root = fresh_folder_with_plain_model("trafficloc_init_context", be);
  TrainOptions o = tiny_run(root / "with_context");
  o.model.fine_context = true;
  o.init = (root / "plain.model").string();
  o.max_steps = 2;
  EXPECT_NO_THROW(train(o, be));

  model::ModelConfig with = test::tiny_config();
  with.fine_context = true;
  const model::TrafficLocNet context(nn::Scope::root(be, 4), with);
  model::save_model(context, (root / "context.model").string(), false);
  TrainOptions back = tiny_run(root / "without");
  back.init = (root / "context.model").string();
  back.max_steps = 1;
  expect_refused(back, be, {"--fine-context"}, "a model with the fine context started a run without it");
  fs::remove_all(root);
}

}  // namespace
}  // namespace trafficloc::train

namespace trafficloc::train {
namespace {

// --init from a model without refine blocks into a run with them starts them as the identity;
// a model with more blocks than the run is refused, and so is a resume with other model options.
TEST(TrainerInit, RefineBlocksJoinARunAndItsResumeKeepsThem) {
  cpu::CpuBackend be(1);
  const fs::path root = fresh_folder_with_plain_model("trafficloc_init_blocks", be);
  TrainOptions o = tiny_run(root / "with_blocks");
  o.model.token_blocks = 1;
  o.model.fine_blocks = 2;
  o.init = (root / "plain.model").string();
  o.max_steps = 2;
  EXPECT_NO_THROW(train(o, be));

  TrainOptions other = o;  // the same run folder, resumed without its blocks
  other.resume = true;
  other.model.fine_blocks = 0;
  expect_refused(other, be, {"model options", "fine_blocks 2 (now absent)"},
                 "a resume with other model options was accepted");
  o.resume = true;
  o.max_steps = 1;
  EXPECT_NO_THROW(train(o, be));

  model::ModelConfig more = test::tiny_config();
  more.fine_blocks = 3;
  const model::TrafficLocNet three(nn::Scope::root(be, 4), more);
  model::save_model(three, (root / "three.model").string(), false);
  TrainOptions fewer = tiny_run(root / "fewer");
  fewer.model.fine_blocks = 2;
  fewer.init = (root / "three.model").string();
  fewer.max_steps = 1;
  expect_refused(fewer, be, {"--fine-blocks 3"}, "a model with 3 fine blocks started a run with 2");
  fs::remove_all(root);
}

}  // namespace
}  // namespace trafficloc::train

namespace trafficloc::train {
namespace {

using json = nlohmann::json;

// The named tensors of a model or checkpoint file.
std::map<std::string, std::vector<float>> tensors_of(const fs::path& file) {
  std::map<std::string, std::vector<float>> out;
  for (const nn::TensorRecord& r : nn::read_model_file(file.string()).tensors) out[r.name] = r.values;
  return out;
}

double abs_sum(const std::vector<float>& x) {
  double s = 0;
  for (float e : x) s += std::abs(e);
  return s;
}

// --new-lr-scale: the parameters --init's model lacks take Adam steps at the scaled rate (after
// one step a zero-started convolution has moved 8x as far, every other parameter exactly as
// far), the checkpoint names them, and a resume keeps the scale and refuses to drop it.
TEST(TrainerInit, NewPartsTrainAtTheirOwnRateAndAResumeKeepsIt) {
  cpu::CpuBackend be(1);
  const fs::path root = fresh_folder_with_plain_model("trafficloc_init_lr", be);
  const auto run = [&](const std::string& name, double scale) {
    TrainOptions o = tiny_run(root / name);
    o.model.fine_blocks = 1;
    o.init = (root / "plain.model").string();
    o.new_lr_scale = scale;
    o.max_steps = 1;
    return o;
  };
  EXPECT_NO_THROW(train(run("plain_rate", 1.0), be));
  EXPECT_NO_THROW(train(run("scaled", 8.0), be));
  const auto plain_rate = tensors_of(root / "plain_rate" / "last.ckpt"),
             scaled = tensors_of(root / "scaled" / "last.ckpt");
  int joined = 0;
  for (const auto& [name, values] : scaled) {
    if (name.rfind("optimizer.", 0) == 0) continue;
    if (name.rfind("fine_blocks.", 0) == 0) {
      ++joined;
      if (name.find("conv2.weight") != std::string::npos) {  // zero at the start: the step itself
        EXPECT_NEAR(abs_sum(values) / abs_sum(plain_rate.at(name)), 8.0, 1e-3) << name;
      }
    } else {
      EXPECT_EQ(values, plain_rate.at(name)) << name << " is not new to the model but moved differently";
    }
  }
  EXPECT_EQ(joined, 4);  // conv1 and conv2, weight and bias
  const json state = json::parse(nn::read_model_file((root / "scaled" / "last.ckpt").string()).state_json);
  ASSERT_TRUE(state.contains("new_parameters"));
  for (const std::string& name : state["new_parameters"].get<std::vector<std::string>>())
    EXPECT_EQ(name.rfind("fine_blocks.", 0), 0u) << name;
  EXPECT_EQ(state["new_parameters"].size(), 4u);

  // Resumed for a second step it equals a run of two steps; resumed without the scale it is refused.
  TrainOptions resumed = run("scaled", 8.0);
  resumed.resume = true;
  TrainOptions without = resumed;
  without.new_lr_scale = 1.0;
  expect_refused(without, be, {"new_lr_scale 8"}, "a resume without the run's learning-rate scale was accepted");
  EXPECT_NO_THROW(train(resumed, be));
  TrainOptions straight = run("straight", 8.0);
  straight.max_steps = 2;
  EXPECT_NO_THROW(train(straight, be));
  EXPECT_EQ(read_all(root / "scaled" / "last.ckpt"), read_all(root / "straight" / "last.ckpt"))
      << "the resumed run lost its learning-rate scale";

  TrainOptions no_init = tiny_run(root / "no_init");
  no_init.new_lr_scale = 8.0;
  EXPECT_THROW(train(no_init, be), Error);  // no --init: nothing is new
  fs::remove_all(root);
}

// The log's learning-rate column: step -> rate of the update that ended at that step.
std::map<long long, double> logged_lr(const fs::path& run) {
  std::ifstream f(run / "log.csv");
  std::map<long long, double> lr;
  std::string line;
  std::getline(f, line);  // header: step,epoch,lr,...
  while (std::getline(f, line)) {
    std::stringstream row(line);
    std::string step, epoch, rate;
    std::getline(row, step, ',');
    std::getline(row, epoch, ',');
    std::getline(row, rate, ',');
    lr[std::stoll(step)] = std::stod(rate);
  }
  return lr;
}

// --accumulate 2: one Adam step on the mean of two pairs' gradients. After its first step Adam's
// first moment is (1 - beta1) g = 0.1 g. A run at rate 0 (its weights stay put, so its second
// pair sees the same weights) gives m1 = 0.1 g_a after one step, m2 = 0.9 m1 + 0.1 g_b after
// two, so the accumulated run must hold 0.1 (g_a + g_b) / 2 = (0.1 m1 + m2) / 2.
TEST(TrainerUpdates, AccumulatedPairsTakeOneStepOnTheirMeanGradient) {
  cpu::CpuBackend be(1);
  const fs::path root = fresh_folder("trafficloc_accumulate");
  const auto plain_steps = [&](const std::string& name) {
    TrainOptions o = tiny_run(root / name);
    o.clip_grad_norm = 0;  // the mean itself, not a clipped one
    o.weight_decay = 0;
    return o;
  };
  TrainOptions accumulated = plain_steps("accumulated");
  accumulated.accumulate = 2;
  accumulated.max_steps = 2;
  EXPECT_NO_THROW(train(accumulated, be));
  TrainOptions still = plain_steps("still");
  still.lr = 0;
  still.max_steps = 1;
  EXPECT_NO_THROW(train(still, be));
  const auto one = tensors_of(root / "still" / "last.ckpt");
  still.resume = true;
  EXPECT_NO_THROW(train(still, be));
  const auto two = tensors_of(root / "still" / "last.ckpt");
  const auto acc = tensors_of(root / "accumulated" / "last.ckpt");
  EXPECT_EQ(acc.at("optimizer.t").front(), 1.f);  // one update for two pairs
  EXPECT_EQ(two.at("optimizer.t").front(), 2.f);
  int compared = 0;
  double largest = 0;
  for (const auto& [name, m] : acc) {
    if (name.rfind("optimizer.m.", 0) != 0) continue;
    ++compared;
    for (std::size_t i = 0; i < m.size(); ++i) {
      const double expected = (0.1 * one.at(name)[i] + two.at(name)[i]) / 2;
      largest = std::max(largest, std::abs(expected));
      EXPECT_NEAR(m[i], expected, 1e-5 * std::abs(expected) + 1e-9) << name << "[" << i << "]";
      if (::testing::Test::HasFailure()) break;
    }
  }
  EXPECT_GT(compared, 10);
  EXPECT_GT(largest, 1e-6);  // the gradients are not all zero
  fs::remove_all(root);
}

// With 3 pairs per update (which divides neither the checkpoint period of 20 nor the epoch of
// 54 pairs), a run stopped after 10 steps stops at the end of its update (12) and, resumed to
// 24, ends byte for byte as a run straight to 24, each logged step once.
TEST(TrainerUpdates, AnAccumulatingRunStopsBetweenUpdatesAndResumesExactly) {
  cpu::CpuBackend be(1);
  const fs::path root = fresh_folder("trafficloc_accumulate_resume");
  const auto run = [&](const std::string& name, std::int64_t steps) {
    TrainOptions o = tiny_run(root / name);
    o.accumulate = 3;
    o.max_steps = steps;
    return o;
  };
  const TrainReport first = train(run("stopped", 10), be);
  EXPECT_EQ(first.steps, 12);
  EXPECT_FALSE(first.finished);
  TrainOptions resumed = run("stopped", 12);
  resumed.resume = true;
  TrainOptions other_accumulation = resumed;
  other_accumulation.accumulate = 2;
  expect_refused(other_accumulation, be, {"accumulate 3"}, "a resume with another accumulation was accepted");
  EXPECT_EQ(train(resumed, be).steps, 24);
  EXPECT_EQ(train(run("straight", 24), be).steps, 24);
  EXPECT_EQ(read_all(root / "stopped" / "last.ckpt"), read_all(root / "straight" / "last.ckpt"));
  EXPECT_EQ(logged_steps(root / "stopped"), logged_steps(root / "straight"));
  fs::remove_all(root);
}

// --lr-anneal-steps 40: the rate of the update starting at step s is lr (1 - s / 40); the run
// ends at step 40 as finished, and a resume of it has nothing left to train.
TEST(TrainerUpdates, AnnealingDecaysTheRateToZeroAndEndsTheRun) {
  cpu::CpuBackend be(1);
  const fs::path root = fresh_folder("trafficloc_anneal");
  TrainOptions o = tiny_run(root / "annealed");
  o.lr = 1e-3f;
  o.lr_anneal_steps = 40;
  const TrainReport r = train(o, be);
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.steps, 40);
  const auto lr = logged_lr(root / "annealed");
  ASSERT_EQ(lr.size(), 2u);
  EXPECT_NEAR(lr.at(20), 1e-3 * (1 - 19.0 / 40), 1e-9);
  EXPECT_NEAR(lr.at(40), 1e-3 * (1 - 39.0 / 40), 1e-9);
  const std::string done = read_all(root / "annealed" / "last.ckpt");
  o.resume = true;
  const TrainReport again = train(o, be);
  EXPECT_TRUE(again.finished);
  EXPECT_EQ(again.steps, 40);
  EXPECT_EQ(read_all(root / "annealed" / "last.ckpt"), done);
  fs::remove_all(root);
}

}  // namespace
}  // namespace trafficloc::train
