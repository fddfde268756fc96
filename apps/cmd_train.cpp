// `trafficloc train`: train the TrafficLoc network on a dataset, resumable.
#include <cstdio>

#include "args.hpp"
#include "backend_choice.hpp"
#include "command.hpp"
#include <nlohmann/json.hpp>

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
       {"preset", "model preset: edge or paper", true, "edge"},
       {"backbone", "image backbone: mobilenet (pretrained, frozen) or scratch", true, ""},
       {"unfreeze-backbone", "train the pretrained backbone too", false, ""},
       {"backend", "cpu or vulkan", true, "cpu"},
       {"device", "Vulkan device index or name substring", true, ""},
       {"threads", "CPU backend threads (0: all cores)", true, "0"},
       {"epochs", "epochs", true, "25"},
       {"images-per-tile", "B: images per tile per epoch", true, "8"},
       {"max-intersections", "train on the first N train intersections only", true, "-1"},
       {"lr", "Adam learning rate", true, "5e-4"},
       {"lr-halve-every", "halve the learning rate every N epochs", true, "5"},
       {"warmup", "linear learning-rate warm-up over this many steps", true, "0"},
       {"pairs", "kappa: sampled ground-truth pairs per step", true, "64"},
       {"max-minutes", "stop with a checkpoint after this many minutes", true, "-1"},
       {"checkpoint-every", "steps between checkpoints", true, "200"},
       {"seed", "seed of initialisation, sampling and augmentation", true, "1"},
       {"no-gal", "ablation: no Geometry-guided Attention Loss", false, ""},
       {"gal-l1", "GAL as L1 on sigmoid (the authors' code) instead of BCE", false, ""},
       {"no-dta", "ablation: no Dense Training Alignment", false, ""},
       {"ncl", "ablation: normal contrastive learning (inter-modal pairs only) instead of ICL", false, ""},
       {"no-fine", "ablation: no fine matching losses", false, ""},
       {"coarse-ce", "add a cross-entropy of each sampled group's similarity row at its true patch (not in the paper)", false, ""},
       {"max-rotation", "largest random z-rotation of the tiles, degrees", true, "360"},
       {"no-augment", "no crop / rotation / shift augmentation", false, ""},
       {"val-every", "validate after each epoch on every K-th held-out image (0: no validation)", true, "32"},
       {"init", "start from the weights of this model file (same preset) instead of the seed", true, ""},
       {"resume", "continue the run in --out from last.ckpt", false, ""},
       {"quiet", "no progress lines", false, ""}});
  if (!p.parse(args)) return 0;
  if (!p.positional().empty()) throw UsageError("unexpected argument '" + p.positional()[0] + "'");
  train::TrainOptions o;
  o.data = p.get("data");
  o.out = p.get("out");
  if (o.data.empty()) throw UsageError("--data DIR is required");
  if (o.out.empty()) throw UsageError("--out DIR is required");
  o.model = model::model_preset(p.get("preset"));
  if (!p.get("backbone").empty()) o.model.backbone = p.get("backbone");
  if (p.has("unfreeze-backbone")) o.model.freeze_backbone = false;
  model::validate(o.model);
  o.epochs = p.get_int("epochs");
  o.images_per_tile = p.get_int("images-per-tile");
  o.max_intersections = p.get_int("max-intersections");
  o.lr = float(p.get_double("lr"));
  o.lr_halve_every = p.get_int("lr-halve-every");
  o.losses.pairs = p.get_int("pairs");
  o.warmup_steps = p.get_int("warmup");
  o.max_minutes = p.get_double("max-minutes");
  o.checkpoint_every = p.get_int("checkpoint-every");
  o.seed = std::uint64_t(p.get_int("seed"));
  o.losses.gal = !p.has("no-gal");
  if (p.has("gal-l1")) o.losses.gal_variant = train::GalVariant::l1;
  o.losses.dta = !p.has("no-dta");
  o.losses.icl = !p.has("ncl");
  o.losses.fine = !p.has("no-fine");
  o.losses.coarse_ce = p.has("coarse-ce");
  o.sampling.max_rotation_deg = p.get_double("max-rotation");
  if (o.sampling.max_rotation_deg < 0 || o.sampling.max_rotation_deg > 360) throw UsageError("--max-rotation expects degrees in [0, 360]");
  o.sampling.augment = !p.has("no-augment");
  o.resume = p.has("resume");
  o.init = p.get("init");
  o.quiet = p.has("quiet");
  if (o.epochs < 1 || o.images_per_tile < 1 || o.lr <= 0 || o.lr_halve_every < 1 || o.losses.pairs < 2 || o.warmup_steps < 0 ||
      o.checkpoint_every < 1)
    throw UsageError("--epochs, --images-per-tile, --lr, --lr-halve-every, --checkpoint-every must be positive, --pairs >= 2");
  const int val_every = p.get_int("val-every");
  if (val_every < 0) throw UsageError("--val-every must be >= 0");
  if (val_every > 0)
    o.validate = [&o, val_every](const model::TrafficLocNet& net, int) {
      // The held-out images of the train intersections through the real pose path.
      localize::EvalOptions eo;
      eo.data = o.data;
      eo.split = "val";
      eo.every = val_every;
      eo.validation_every_groups = o.validation_every_groups;
      const localize::EvalResult r = localize::evaluate(net, eo);
      const SplitSummary& s = r.summary;
      // Score: registration recall, ties broken by the median rotation error (medians are over
      // the images with a pose; "failed" counts those without).
      return nlohmann::json{{"images", s.images}, {"failed", s.failures}, {"rr", s.registration_recall}, {"median_rre_deg", s.rre_euler_deg.median},
                            {"median_rte_m", s.rte_m.median}, {"score", s.registration_recall - 1e-3 * s.rre_euler_deg.median}}
          .dump();
    };
  auto backend = make_backend(p.get("backend"), p.get("device"), p.get_int("threads"));
  const train::TrainReport r = train::train(o, *backend);
  std::printf("train: %lld steps, %d epochs done, %.1f samples/s, %.0f s%s\n", (long long)r.steps, r.epochs_done,
              r.samples_per_second, r.seconds, r.finished ? "" : " (stopped by --max-minutes; --resume continues)");
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(train, "train", "train the TrafficLoc network on a dataset (resumable)", run_train);

}  // namespace trafficloc::cli
