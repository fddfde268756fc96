// `trafficloc train`: train the TrafficLoc network on a dataset, resumable.
#include <cstdio>
#include <filesystem>
#include <optional>

#include "args.hpp"
#include "backend_choice.hpp"
#include "command.hpp"
#include <nlohmann/json.hpp>

#include "trafficloc/core/error.hpp"
#include "trafficloc/localize/evaluation.hpp"
#include "trafficloc/model/config.hpp"
#include "trafficloc/train/trainer.hpp"

namespace trafficloc::cli {
namespace {

int run_train(const Args& args) {
  ArgParser p(
      "trafficloc train --data DIR --out runs/NAME [--preset edge|paper] [--resume] [options]\n"
      "Trains the network on a dataset's train split (docs/training.md): B images per tile per epoch,\n"
      "the paper's augmentations and losses, Adam with the learning rate halved every few epochs.\n"
      "Writes runs/NAME/last.ckpt (resume with --resume), epoch_N.model and log.csv.",
      {{"data", "dataset folder (trafficloc synth output or the documented format)", true, ""},
       {"out", "run folder", true, ""},
       choice_option("preset", "model preset: edge or paper", "edge", {"edge", "paper"}),
       choice_option("backbone", "image backbone: mobilenet (pretrained, frozen) or scratch", "",
                     {"mobilenet", "scratch"}),
       flag_option("unfreeze-backbone", "train the pretrained backbone too"),
       choice_option("backend", "cpu or vulkan", "cpu", {"cpu", "vulkan"}),
       device_option(),
       device_profile_option(),
       threads_option(),
       integer_option("epochs", "epochs", "25", 1),
       integer_option("images-per-tile", "B: images per tile per epoch", "8", 1),
       integer_option("max-intersections", "train on the first N train intersections only (-1: all)", "-1", -1),
       positive_number_option("lr", "Adam learning rate", "5e-4"),
       integer_option("lr-halve-every", "halve the learning rate every N epochs", "5", 1),
       number_option("clip-grad", "clip the global gradient norm to this value (0: no clipping)", "0.5", 0),
       number_option("weight-decay", "decoupled weight decay (AdamW; 0: plain Adam)", "0.05", 0),
       number_option("new-lr-scale",
                     "multiply the learning rate of the parameters the --init model lacks (fine context head, refine "
                     "blocks) by this, so zero-started parts grow beside a settled model",
                     "1", 0),
       integer_option("warmup", "linear learning-rate warm-up over this many steps", "0", 0),
       integer_option("lr-anneal-steps",
                      "decay the learning rate linearly to zero at this step of the run (pairs, counted from its "
                      "start); the run ends there (0: off)",
                      "0", 0),
       integer_option("accumulate",
                      "pairs per optimizer update: their gradients are averaged, then clipped, then one Adam step", "1",
                      1, 4096),
       integer_option("pairs", "kappa: sampled ground-truth pairs per step", "64", 2),
       number_option("max-minutes", "stop with a checkpoint after this many minutes (-1: no limit)", "-1", -1),
       integer_option("max-steps", "stop with a checkpoint after this many steps (0: no limit)", "0", 0),
       integer_option("checkpoint-every", "steps between checkpoints", "200", 1),
       integer_option("seed", "seed of initialisation, sampling and augmentation", "1", 0),
       flag_option("no-gal", "ablation: no Geometry-guided Attention Loss"),
       flag_option("gal-l1", "GAL as L1 on sigmoid (the authors' code) instead of BCE"),
       flag_option("no-dta", "ablation: no Dense Training Alignment"),
       flag_option("ncl", "ablation: normal contrastive learning (inter-modal pairs only) instead of ICL"),
       flag_option("no-fine", "ablation: no fine matching losses"),
       flag_option("no-coarse-ce",
                   "no cross-entropy of each sampled group's similarity row at its true patch (not in the paper; on by "
                   "default)"),
       flag_option("coarse-ce", "the coarse cross-entropy (the default; kept for older command lines)"),
       number_option("max-rotation", "largest random z-rotation of the tiles, degrees", "360", 0, 360),
       flag_option("no-augment", "no crop / rotation / shift / colour augmentation"),
       flag_option("no-colour-jitter", "no colour jitter (brightness, contrast, saturation 0.2, hue 0.1)"),
       flag_option(
           "camera-effects",
           "also blur (sigma 0.3-1.5 px), add noise (1-5 levels) and JPEG-compress (quality 30-90) the training "
           "images, each with probability 0.5 (beyond the paper)"),
       flag_option("fine-context",
                   "feed the fused image tokens top-down into the fine map (a model option, beyond the paper; its "
                   "head starts at zero, so an --init model without it matches as before until it trains)"),
       integer_option("token-blocks",
                      "trainable residual 3x3 blocks on the image tokens at 1/16 (a model option, beyond the paper; "
                      "new blocks start as the identity), at most 8",
                      "0", 0),
       integer_option("fine-blocks",
                      "trainable residual 3x3 blocks on the fine map at 1/4 (a model option, beyond the paper; new "
                      "blocks start as the identity), at most 8",
                      "0", 0),
       integer_option("val-every", "validate after each epoch on every K-th held-out image (0: no validation)", "32",
                      0),
       {"init", "start from the weights of this model file (same preset) instead of the seed", true, ""},
       flag_option("resume", "continue the run in --out from last.ckpt"),
       flag_option("quiet", "no progress lines")});
  if (!p.parse(args)) return 0;
  train::TrainOptions o;
  o.data = p.get("data");
  o.out = p.get("out");
  if (o.data.empty()) throw UsageError("--data DIR is required");
  if (o.out.empty()) throw UsageError("--out DIR is required");
  o.model = model::model_preset(p.get("preset"));
  if (!p.get("backbone").empty()) o.model.backbone = p.get("backbone");
  if (p.has("unfreeze-backbone")) o.model.freeze_backbone = false;
  if (p.has("fine-context")) o.model.fine_context = true;
  o.model.token_blocks = p.get_int("token-blocks");
  o.model.fine_blocks = p.get_int("fine-blocks");
  try {
    model::validate(o.model);
  } catch (const Error& e) {  // a backbone the preset cannot take, too many blocks
    throw UsageError(e.what());
  }
  o.epochs = p.get_int("epochs");
  o.images_per_tile = p.get_int("images-per-tile");
  o.max_intersections = p.get_int("max-intersections");
  o.lr = float(p.get_double("lr"));
  o.lr_halve_every = p.get_int("lr-halve-every");
  o.losses.pairs = p.get_int("pairs");
  o.warmup_steps = p.get_int("warmup");
  o.lr_anneal_steps = p.get_integer("lr-anneal-steps");
  o.accumulate = p.get_int("accumulate");
  o.clip_grad_norm = p.get_double("clip-grad");
  o.weight_decay = p.get_double("weight-decay");
  o.new_lr_scale = p.get_double("new-lr-scale");
  o.max_minutes = p.get_double("max-minutes");
  o.checkpoint_every = p.get_int("checkpoint-every");
  o.max_steps = p.get_int("max-steps");
  o.seed = std::uint64_t(p.get_int("seed"));
  o.losses.gal = !p.has("no-gal");
  if (p.has("gal-l1")) o.losses.gal_variant = train::GalVariant::l1;
  o.losses.dta = !p.has("no-dta");
  o.losses.icl = !p.has("ncl");
  o.losses.fine = !p.has("no-fine");
  if (p.has("no-coarse-ce") && p.has("coarse-ce"))
    throw UsageError("--coarse-ce and --no-coarse-ce contradict each other");
  o.losses.coarse_ce = !p.has("no-coarse-ce");
  o.sampling.max_rotation_deg = p.get_double("max-rotation");
  o.sampling.augment = !p.has("no-augment");
  o.sampling.colour_jitter = !p.has("no-colour-jitter");
  o.sampling.camera_effects = p.has("camera-effects");
  o.resume = p.has("resume");
  o.init = p.get("init");
  o.quiet = p.has("quiet");
  const int val_every = p.get_int("val-every");
  if (val_every > 0)
    o.validate = [&o, val_every](const model::TrafficLocNet& net, int) {
      // The held-out images of the train intersections through the real pose path.
      localize::EvalOptions eo;
      eo.data = o.data;
      eo.split = "val";
      eo.every = val_every;
      eo.validation_every_groups = o.validation_every_groups;
      eo.allow_missing = true;  // the intersections trained on are those present (the trainer says how many)
      const localize::EvalResult r = localize::evaluate(net, eo);
      const SplitSummary& s = r.summary;
      // Score: registration recall, ties broken by the median rotation error (medians are over
      // the images with a pose; "failed" counts those without).
      return nlohmann::json{{"images", s.images}, {"failed", s.failures}, {"rr", s.registration_recall}, {"median_rre_deg", s.rre_euler_deg.median},
                            {"median_rte_m", s.rte_m.median}, {"score", s.registration_recall - 1e-3 * s.rre_euler_deg.median}}
          .dump();
    };
  if (!o.init.empty() && !std::filesystem::is_regular_file(o.init))
    throw UsageError("--init " + o.init + ": no such model file");
  auto backend = make_backend(p.get("backend"), vulkan_options(p), p.get_int("threads"));
  // A run that fails before its first checkpoint leaves no run folder behind (one with a
  // checkpoint stays: --resume continues it).
  const std::optional<std::filesystem::path> created = missing_ancestor(o.out);
  train::TrainReport r;
  try {
    r = train::train(o, *backend);
  } catch (...) {
    std::error_code ec;
    if (created && !std::filesystem::exists(std::filesystem::path(o.out) / "last.ckpt", ec))
      std::filesystem::remove_all(*created, ec);
    throw;
  }
  std::printf("train: %lld steps, %d epochs done, %.1f samples/s, %.0f s%s\n", (long long)r.steps, r.epochs_done,
              r.samples_per_second, r.seconds,
              r.finished ? "" : " (stopped by --max-minutes or --max-steps; --resume continues)");
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(train, "train", "train the TrafficLoc network on a dataset (resumable)", run_train);

}  // namespace trafficloc::cli
