#include "trafficloc/train/trainer.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <unordered_set>

#include "trafficloc/core/error.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/nn/checkpoint.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/nn/model_file.hpp"
#include "trafficloc/nn/schedule.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/train/grad_clip.hpp"

namespace trafficloc::train {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::vector<Pair> epoch_pairs(const std::vector<std::vector<std::vector<int>>>& images_of_tile, int images_per_tile,
                              std::uint64_t seed, int epoch) {
  std::mt19937_64 rng(seed * 1000003ull + std::uint64_t(epoch));
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < images_of_tile.size(); ++i)
    for (std::size_t t = 0; t < images_of_tile[i].size(); ++t) {
      std::vector<int> imgs = images_of_tile[i][t];
      std::shuffle(imgs.begin(), imgs.end(), rng);
      for (int k = 0; k < std::min<int>(images_per_tile, int(imgs.size())); ++k)
        pairs.push_back({int(i), int(t), imgs[k]});
    }
  std::shuffle(pairs.begin(), pairs.end(), rng);
  return pairs;
}

namespace {

struct Scene {
  io::IntersectionRecord record;
  PointCloud map;
  std::vector<Tile> tiles;  // matching record.tiles
};

std::string options_json(const TrainOptions& o) {
  const LossSwitches& s = o.losses;
  json j{{"data", o.data},
         {"init", o.init},
         {"epochs", o.epochs},
         {"images_per_tile", o.images_per_tile},
         {"max_intersections", o.max_intersections},
         {"lr", o.lr},
         {"lr_halve_every", o.lr_halve_every},
         {"warmup_steps", o.warmup_steps},
         {"weight_decay", o.weight_decay},
         {"clip_grad_norm", o.clip_grad_norm},
         {"seed", o.seed},
         {"validation_every_groups", o.validation_every_groups},
         {"augment", o.sampling.augment},
         {"min_crop_scale", o.sampling.min_crop_scale},
         {"colour_jitter", o.sampling.colour_jitter},
         {"losses",
          {{"gal", s.gal},
           {"gal_variant", s.gal_variant == GalVariant::bce ? "bce" : "l1"},
           {"frustum", s.frustum},
           {"icl", s.icl},
           {"dta", s.dta},
           {"fine", s.fine},
           {"pairs", s.pairs},
           {"coarse_ce", s.coarse_ce}}},
         {"max_rotation_deg", o.sampling.max_rotation_deg}};
  // Only when on, so that runs started before the option existed keep their settings.
  if (o.sampling.camera_effects) j["camera_effects"] = true;
  if (o.new_lr_scale != 1.0) j["new_lr_scale"] = o.new_lr_scale;
  if (o.lr_anneal_steps > 0) j["lr_anneal_steps"] = o.lr_anneal_steps;
  if (o.accumulate != 1) j["accumulate"] = o.accumulate;
  return j.dump();
}

// A resumed run continues from its checkpoint's step: rows that a killed run logged after it
// would appear twice (with other losses) once the steps are trained again, so they go.
void cut_log_after(const fs::path& log, std::int64_t step) {
  if (!fs::exists(log)) return;
  std::ifstream in(log);
  std::string kept, line;
  for (bool header = true; std::getline(in, line); header = false) {
    long long row_step = 0;
    const auto [end, ec] = std::from_chars(line.data(), line.data() + line.size(), row_step);
    if (header || (ec == std::errc() && end != line.data() && row_step <= step)) kept += line + "\n";
  }
  in.close();
  const fs::path tmp = log.string() + ".tmp";
  std::ofstream(tmp) << kept;
  fs::rename(tmp, log);
}

// One optimizer update on the gradients that `pairs` pairs have added up: their mean, clipped to
// `clip_norm` (0: not clipped), one Adam step at `lr`. Returns the norm before clipping.
ClipResult apply_update(nn::Adam& adam, int pairs, double clip_norm, float lr) {
  if (pairs > 1) scale_gradients(adam.parameters(), 1.0 / pairs);
  const ClipResult clip =
      clip_norm > 0 ? clip_grad_norm(adam.parameters(), clip_norm) : ClipResult{grad_norm(adam.parameters()), false};
  adam.set_lr(lr);
  adam.step();
  return clip;
}

}  // namespace

TrainReport train(const TrainOptions& o, Backend& be) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  TL_CHECK(o.clip_grad_norm >= 0, "train: the gradient clipping norm must be >= 0 (0: off), got " << o.clip_grad_norm);
  TL_CHECK(std::isfinite(o.new_lr_scale) && o.new_lr_scale > 0,
           "train: the learning-rate scale of new parameters must be > 0, got " << o.new_lr_scale);
  TL_CHECK(
      o.new_lr_scale == 1.0 || !o.init.empty() || o.resume,
      "train: a learning-rate scale of new parameters needs --init (the parameters its model lacks are the new ones)");
  TL_CHECK(o.accumulate >= 1 && o.accumulate <= 4096,
           "train: pairs per update (--accumulate) must be in 1..4096, got " << o.accumulate);
  TL_CHECK(o.lr_anneal_steps >= 0, "train: the annealing length must be >= 0 (0: off), got " << o.lr_anneal_steps);
  io::Dataset data(o.data);
  const auto split = data.index().splits.find("train");
  TL_CHECK(split != data.index().splits.end() && !split->second.empty(), "train: dataset " << o.data << " has no train split");
  std::vector<std::string> names = split->second;
  if (o.max_intersections > 0 && int(names.size()) > o.max_intersections) names.resize(std::size_t(o.max_intersections));
  const fs::path ckpt = fs::path(o.out) / "last.ckpt";
  const bool resuming = o.resume && fs::exists(ckpt);
  // A resumed run trains on exactly the intersections it started with (its epochs' pairs are
  // drawn from them): regenerated data must hold them all, and more do not join it.
  if (resuming) {
    const nn::ModelFileContents saved = nn::read_model_file(ckpt.string());
    // The model options (--fine-context, --token-blocks, ...) are the run's: a resume with other
    // ones would not find the tensors it expects.
    const json run_model = json::parse(model::to_json(model::model_config_from_json(saved.config_json)));
    const json now_model = json::parse(model::to_json(o.model));
    std::set<std::string> keys;
    for (const json* side : {&run_model, &now_model})
      for (const auto& item : side->items()) keys.insert(item.key());
    std::string model_differs;
    for (const std::string& key : keys) {  // an absent option is off (older configs leave them out)
      const auto text = [&](const json& j) { return j.contains(key) ? j[key].dump() : std::string("absent"); };
      if (text(run_model) != text(now_model))
        model_differs +=
            (model_differs.empty() ? "" : ", ") + key + " " + text(run_model) + " (now " + text(now_model) + ")";
    }
    TL_CHECK(model_differs.empty(), "train --resume: the run in "
                                        << o.out << " trains another model: " << model_differs
                                        << "; resume it with the model options it was started with");
    const json st = json::parse(saved.state_json);
    if (st.contains("intersections")) {
      names = st.at("intersections").get<std::vector<std::string>>();
      for (const std::string& name : names)
        TL_CHECK(fs::exists(fs::path(data.folder(name)) / "intersection.json"),
                 "train: the run in " << o.out << " trains on " << name << ", which " << o.data
                                      << " does not hold: generate it first (trafficloc synth --resume --only " << name
                                      << ")");
    }
  }

  // Maps and tiles stay in memory: every step needs one, loading a map takes longer than a step.
  std::vector<Scene> scenes;
  std::vector<std::vector<std::vector<int>>> images_of_tile;
  std::size_t train_images = 0;
  std::vector<std::string> trained;
  for (const std::string& name : names) {
    // A dataset generated in part (synth --only) lists intersections it does not hold yet.
    if (!fs::exists(fs::path(data.folder(name)) / "intersection.json")) continue;
    trained.push_back(name);
    Scene sc;
    sc.record = data.intersection(name);
    sc.map = data.map(sc.record);
    const std::vector<Tile> tiles = make_tiles(sc.map);
    std::vector<std::vector<int>> per_tile;
    for (const io::TileRecord& tr : sc.record.tiles) {
      const Tile* match = find_tile(tiles, tr.min_corner);
      if (!match) continue;
      std::vector<int> imgs;
      for (int i : tr.images) {
        const io::ImageRecord& ir = sc.record.images[std::size_t(i)];
        if (ir.split == "train" && ir.capture_group % o.validation_every_groups != 0) imgs.push_back(i);
      }
      if (imgs.empty()) continue;
      sc.tiles.push_back(*match);
      per_tile.push_back(std::move(imgs));
      train_images += per_tile.back().size();
    }
    scenes.push_back(std::move(sc));
    images_of_tile.push_back(std::move(per_tile));
  }

  TL_CHECK(!scenes.empty(), "train: no train intersection of " << o.data << " has been generated");
  // Pairs come from the tiles' image lists, which only the generator writes (a dataset from
  // another tool has none): without them an epoch would have no step.
  TL_CHECK(train_images > 0, "train: no map tile of "
                                 << o.data << "'s train intersections lists a train image (tiles[] of "
                                 << "intersection.json, written by trafficloc synth): training needs them");
  fs::create_directories(o.out);
  TL_CHECK(o.resume || !fs::exists(ckpt), "train: " << o.out << " already holds a run (use --resume to continue it)");
  model::TrafficLocNet net(nn::Scope::root(be, o.seed), o.model);
  std::vector<std::string> new_parameters;  // absent from --init: trained at lr x new_lr_scale
  if (!o.init.empty() && !resuming) {
    const nn::ModelFileContents init = nn::read_model_file(o.init);
    const model::ModelConfig init_config = model::model_config_from_json(init.config_json);
    TL_CHECK(init_config.preset == o.model.preset, "train: --init " << o.init << " holds a model of another preset");
    TL_CHECK(init_config.fine_context <= o.model.fine_context,
             "train: --init " << o.init << " has the fine context head (train it with --fine-context)");
    TL_CHECK(init_config.token_blocks <= o.model.token_blocks && init_config.fine_blocks <= o.model.fine_blocks,
             "train: --init " << o.init << " has " << init_config.token_blocks << " token and "
                              << init_config.fine_blocks << " fine blocks (train it with at least --token-blocks "
                              << init_config.token_blocks << " --fine-blocks " << init_config.fine_blocks << ")");
    // Frozen parameters (the pretrained backbone) stay the model's own, as a resume rebuilds
    // them (checkpoints leave them out): an fp16 --init file would otherwise round them.
    std::unordered_set<std::string> frozen;
    for (const auto& n : net.named_parameters())
      if (!n.tensor->requires_grad()) frozen.insert(n.name);
    std::vector<nn::TensorRecord> records;
    for (const nn::TensorRecord& r : init.tensors)
      if (!frozen.count(r.name)) records.push_back(r);
    // Parts the --init model does not have (the fine context head, refine blocks beyond its
    // own) start at the model's own values: zero heads and identity blocks, a no-op at first.
    std::unordered_set<std::string> in_init;
    for (const nn::TensorRecord& r : init.tensors) in_init.insert(r.name);
    const auto added = [&](const std::string& name) {
      return !in_init.count(name) && (name.rfind("fine_context_head.", 0) == 0 || name.rfind("token_blocks.", 0) == 0 ||
                                      name.rfind("fine_blocks.", 0) == 0);
    };
    for (nn::TensorRecord& r : nn::snapshot(net)) {
      if (added(r.name)) new_parameters.push_back(r.name);
      if (frozen.count(r.name) || added(r.name)) records.push_back(std::move(r));
    }
    nn::load_weights(net, records);
  }
  nn::AdamOptions ao;
  ao.lr = o.lr;
  ao.weight_decay = float(o.weight_decay);
  ao.decoupled = o.weight_decay > 0;
  nn::Adam adam(net.parameters(), ao);
  int epoch = 0;
  std::int64_t step = 0, index_in_epoch = 0;
  const std::string config_json = model::to_json(o.model), train_json = options_json(o);
  if (resuming) {
    const json st = json::parse(nn::load_checkpoint(ckpt.string(), net, adam));
    // A resume continues the run it was started as: a setting that changes what is trained is
    // an error (the data folder, --init and the number of epochs may change).
    if (st.contains("training")) {
      const json now = json::parse(train_json);
      std::string differs;
      for (const auto& [key, value] : st["training"].items()) {
        if (key == "data" || key == "init" || key == "epochs") continue;
        if (!now.contains(key) || now[key] != value)
          differs += (differs.empty() ? "" : ", ") + key + " " + value.dump() + " (now " +
                     (now.contains(key) ? now[key].dump() : std::string("absent")) + ")";
      }
      // Options written only when on (camera effects, a learning-rate scale) that the run lacks.
      for (const auto& [key, value] : now.items())
        if (!st["training"].contains(key))
          differs += (differs.empty() ? "" : ", ") + key + " absent (now " + value.dump() + ")";
      TL_CHECK(differs.empty(), "train --resume: the run in " << o.out
                                                              << " was started with other settings: " << differs
                                                              << "; resume it with the settings it was started with");
    }
    if (st.contains("new_parameters")) new_parameters = st["new_parameters"].get<std::vector<std::string>>();
    epoch = st.at("epoch").get<int>();
    step = st.at("step").get<std::int64_t>();
    index_in_epoch = st.at("index_in_epoch").get<std::int64_t>();
    if (!o.quiet) std::printf("train: resumed %s at epoch %d, step %lld\n", ckpt.c_str(), epoch, (long long)step);
    cut_log_after(fs::path(o.out) / "log.csv", step);
  } else if (o.resume) {
    // Killed before its first checkpoint: what it logged is not part of this run.
    fs::remove(fs::path(o.out) / "log.csv");
    if (!o.quiet) std::printf("train: no checkpoint in %s: starting fresh\n", o.out.c_str());
  }
  if (o.new_lr_scale != 1.0) {
    const std::unordered_set<std::string> joined(new_parameters.begin(), new_parameters.end());
    std::vector<float> scales;
    for (const auto& n : net.named_parameters())
      if (n.tensor->requires_grad()) scales.push_back(joined.count(n.name) ? float(o.new_lr_scale) : 1.f);
    adam.set_lr_scales(std::move(scales));
    if (!o.quiet)
      std::printf("train: %zu parameter tensors new to the model train at %g x the learning rate\n", joined.size(),
                  o.new_lr_scale);
  }
  auto save = [&]() {
    json st = {{"epoch", epoch},
               {"step", step},
               {"index_in_epoch", index_in_epoch},
               {"intersections", trained},
               {"training", json::parse(train_json)}};
    if (!new_parameters.empty()) st["new_parameters"] = new_parameters;
    nn::save_checkpoint(ckpt.string(), net, adam, config_json, st.dump());
  };
  std::ofstream log(fs::path(o.out) / "log.csv", std::ios::app);
  if (log.tellp() == 0) log << "step,epoch,lr,total,gal,frustum,coarse,dta,fine_ce,fine_l2,visible,pairs,samples_per_s,coarse_ce,grad_norm,clipped\n";
  if (!o.quiet)
    std::printf("train: %zu intersections, %zu train images, %lld parameters (%lld trainable), backend %s\n",
                scenes.size(), train_images, (long long)net.parameter_count(),
                [&] { long long n = 0; for (const auto& p : net.parameters()) n += p.numel(); return n; }(),
                be.name().c_str());

  TrainReport report;
  double best_score = -1e300;
  if (fs::exists(fs::path(o.out) / "val.jsonl")) {  // a resumed run keeps its best so far
    std::ifstream in(fs::path(o.out) / "val.jsonl");
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) best_score = std::max(best_score, json::parse(line).at("score").get<double>());
  }
  tensor::Arena arena(be);
  const auto run_start = clock::now();
  std::int64_t steps_this_run = 0;
  StepLosses avg;
  int avg_n = 0;
  double norm_sum = 0, clipped_steps = 0;  // mean gradient norm (before clipping), share clipped
  int updates_in_row = 0;                  // optimizer updates since the last log row
  int pending = 0;                         // pairs whose gradients wait for the next update
  std::int64_t saved_at = step;            // the step of the newest checkpoint
  float update_lr = 0;                     // the rate at the first pair of the update
  // The learning rate at a step: the epoch's, warmed up, annealed.
  const auto lr_at = [&](float epoch_lr, std::int64_t at) {
    float lr = o.warmup_steps > 0 ? nn::warmup_lr(epoch_lr, at, o.warmup_steps) : epoch_lr;
    if (o.lr_anneal_steps > 0) lr = nn::linear_decay_lr(lr, at, o.lr_anneal_steps);
    return lr;
  };
  const auto annealed = [&] { return o.lr_anneal_steps > 0 && step >= o.lr_anneal_steps; };
  const auto finish = [&](bool finished) {
    report.steps = step;
    report.epochs_done = epoch;
    report.finished = finished;
    report.seconds = std::chrono::duration<double>(clock::now() - t0).count();
    report.samples_per_second =
        steps_this_run / std::max(1e-9, std::chrono::duration<double>(clock::now() - run_start).count());
    return report;
  };
  if (annealed()) return finish(true);  // a resume of a run that has annealed: nothing left
  for (; epoch < o.epochs; ++epoch, index_in_epoch = 0) {
    const std::vector<Pair> pairs = epoch_pairs(images_of_tile, o.images_per_tile, o.seed, epoch);
    const float epoch_lr = nn::step_decay_lr(o.lr, epoch, o.lr_halve_every, 0.5f);
    for (; index_in_epoch < std::int64_t(pairs.size()); ++index_in_epoch) {
      const Pair& pr = pairs[std::size_t(index_in_epoch)];
      const Scene& sc = scenes[std::size_t(pr.intersection)];
      const io::ImageRecord& ir = sc.record.images[std::size_t(pr.image)];
      const std::uint64_t sample_seed = o.seed * 0x9E3779B97F4A7C15ull + std::uint64_t(step);
      const RgbImage image = data.image(sc.record, std::size_t(pr.image));
      DepthMap depth;
      if (!ir.depth.empty()) depth = data.depth(sc.record, std::size_t(pr.image));
      const TrainingSample s = make_training_sample(o.model, image, ir.depth.empty() ? nullptr : &depth, ir.K,
                                                    ir.T_cam_world, sc.map, sc.tiles[std::size_t(pr.tile)], o.sampling,
                                                    sample_seed);
      std::mt19937_64 rng(sample_seed ^ 0x5bd1e995ull);
      if (pending == 0) {
        adam.zero_grad();
        update_lr = lr_at(epoch_lr, step);
      }
      const StepLosses l = train_step(net, s, o.losses, rng);  // adds this pair's gradients
      ++pending;
      ++step;
      ++steps_this_run;
      // Updates end every `accumulate` pairs of the epoch, at its last pair and where the
      // learning rate reaches zero, so checkpoints (taken between updates) resume exactly.
      const bool last_of_epoch = index_in_epoch + 1 == std::int64_t(pairs.size());
      if ((index_in_epoch + 1) % o.accumulate == 0 || last_of_epoch || annealed()) {
        const ClipResult clip = apply_update(adam, pending, o.clip_grad_norm, update_lr);
        pending = 0;
        norm_sum += clip.norm;
        clipped_steps += clip.clipped ? 1 : 0;
        ++updates_in_row;
      }
      const double elapsed = std::chrono::duration<double>(clock::now() - run_start).count();
      const double rate = steps_this_run / std::max(elapsed, 1e-9);
      avg.gal += l.gal, avg.frustum += l.frustum, avg.coarse += l.coarse, avg.dta += l.dta;
      avg.fine_ce += l.fine_ce, avg.fine_l2 += l.fine_l2, avg.visible += l.visible, avg.pairs += l.pairs;
      avg.coarse_ce += l.coarse_ce;
      ++avg_n;
      if (step % 20 == 0) {
        const double n = avg_n, updates = std::max(updates_in_row, 1);
        log << step << ',' << epoch << ',' << adam.lr() << ',' << avg.total() / n << ',' << avg.gal / n << ','
            << avg.frustum / n << ',' << avg.coarse / n << ',' << avg.dta / n << ',' << avg.fine_ce / n << ','
            << avg.fine_l2 / n << ',' << avg.visible / n << ',' << avg.pairs / n << ',' << rate << ','
            << avg.coarse_ce / n << ',' << norm_sum / updates << ',' << clipped_steps / updates << '\n';
        log.flush();
        if (!o.quiet) {
          double left = double(pairs.size() - index_in_epoch) + double(o.epochs - epoch - 1) * double(pairs.size());
          if (o.lr_anneal_steps > 0) left = std::min(left, double(o.lr_anneal_steps - step));
          if (o.max_steps > 0) left = std::min(left, double(o.max_steps - steps_this_run));
          std::printf(
              "epoch %d/%d  step %lld  [%lld/%zu]  loss %.3f (gal %.3f frus %.3f icl %.3f dta %.3f fce %.3f fl2 %.3f)"
              "  |grad| %.3f  %.2f samples/s  eta %.0f min\n",
              epoch + 1, o.epochs, (long long)step, (long long)index_in_epoch + 1, pairs.size(), avg.total() / n,
              avg.gal / n, avg.frustum / n, avg.coarse / n, avg.dta / n, avg.fine_ce / n, avg.fine_l2 / n,
              norm_sum / updates, rate, left / rate / 60);
          std::fflush(stdout);
        }
        avg = {};
        avg_n = 0;
        norm_sum = 0;
        clipped_steps = 0;
        updates_in_row = 0;
      }
      if (pending > 0) continue;  // checkpoints and stops wait for the end of the update
      const bool out_of_time =
          (o.max_minutes > 0 && elapsed > o.max_minutes * 60) || (o.max_steps > 0 && steps_this_run >= o.max_steps);
      // The first update to end at or after each multiple of checkpoint_every saves.
      if (step / o.checkpoint_every > saved_at / o.checkpoint_every || out_of_time || annealed()) {
        ++index_in_epoch;
        save();
        --index_in_epoch;
        saved_at = step;
      }
      if (annealed()) {
        if (!o.quiet) std::printf("train: the learning rate reached zero at step %lld\n", (long long)step);
        return finish(true);
      }
      if (out_of_time) return finish(false);
    }
    // End of an epoch: a checkpoint positioned at the next epoch and this epoch's weights.
    ++epoch;
    index_in_epoch = 0;
    save();
    model::save_model(net, (fs::path(o.out) / ("epoch_" + std::to_string(epoch) + ".model")).string(), false);
    if (o.validate) {
      json v = json::parse(o.validate(net, epoch));
      v["epoch"] = epoch;
      std::ofstream(fs::path(o.out) / "val.jsonl", std::ios::app) << v.dump() << "\n";
      const double score = v.at("score").get<double>();
      if (score > best_score) {
        best_score = score;
        model::save_model(net, (fs::path(o.out) / "best.model").string(), false);
      }
      if (!o.quiet) std::printf("validation after epoch %d: %s\n", epoch, v.dump().c_str());
    }
    --epoch;
  }
  return finish(true);
}

}  // namespace trafficloc::train
