#include "trafficloc/train/training_sample.hpp"

#include <cmath>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/augmentation.hpp"
#include "trafficloc/geometry/patch_grid.hpp"
#include "trafficloc/geometry/tile_groups.hpp"

namespace trafficloc::train {

TrainingSample make_training_sample(const model::ModelConfig& config, const RgbImage& image,
                                    const DepthMap* depth, const Intrinsics& K, const Pose& T_cam_world,
                                    const PointCloud& map, const Tile& tile, const SampleOptions& options,
                                    std::uint64_t seed) {
  TL_CHECK(K.valid() && K.width == image.width && K.height == image.height,
           "training sample: intrinsics of a " << K.width << "x" << K.height << " image for a " << image.width
                                               << "x" << image.height << " image");
  TrainingSample s;
  // Image: a centred window of the network's aspect ratio, resized to the network's size.
  const model::ImageWindow full = model::network_window(image.width, image.height, config);
  int cw = full.w, ch = full.h;
  if (options.augment) {
    std::mt19937_64 rng(seed ^ 0xC0FFEEull);
    const double scale = std::uniform_real_distribution<double>(options.min_crop_scale, 1.0)(rng);
    cw = std::max(16, int(std::lround(cw * scale)));
    ch = std::max(16, int(std::lround(ch * scale)));
  }
  const int x0 = (image.width - cw) / 2, y0 = (image.height - ch) / 2;
  s.image = crop_resize(image, x0, y0, cw, ch, config.image_width, config.image_height);
  s.K = resize_intrinsics(crop_intrinsics(K, x0, y0, cw, ch), config.image_width, config.image_height);
  if (options.augment && options.colour_jitter)
    apply_colour_jitter(s.image, random_colour_jitter(options.colour, seed ^ 0xC010u));
  // After the colour: the camera sees the scene's colours, then blurs, adds noise, compresses.
  if (options.augment && options.camera_effects)
    apply_camera_effects(s.image, random_camera_effects(options.camera, seed ^ 0xCA3Eu), seed ^ 0xCA3Full);
  DepthMap net_depth;
  if (depth) net_depth = crop_resize(*depth, x0, y0, cw, ch, config.image_width, config.image_height);

  // Points: normalised tile, then the z-rotation and xy shift in the normalised frame.
  model::PreparedTile prepared = model::prepare_tile(config, map, tile, seed);
  const TileNormalisation& norm = prepared.normalisation;
  Pose aug;  // T_new_old in normalised units
  if (options.augment) {
    PointAugmentationOptions pa;
    pa.max_rotation = options.max_rotation_deg * M_PI / 180.0;
    pa.max_shift = options.max_shift;
    aug = random_point_augmentation(pa, seed + 2);
  }
  // Only rotation and shift change, so the grouping of the unaugmented points stays valid
  // (FPS and nearest centres are invariant to rigid motions); transform points and centres.
  transform_points(prepared.input.points, aug);
  transform_points(prepared.input.groups.centres, aug);
  s.tile = std::move(prepared.input);
  s.tile_scale = norm.scale;
  // Tile frame q = normalised / scale = R_aug (p - offset) + t_aug / scale (rigid, metric).
  Pose T_tile_world;
  T_tile_world.R = aug.R;
  T_tile_world.t = -aug.R * norm.offset.cast<double>() + aug.t / norm.scale;
  s.T_cam_tile = T_cam_world * T_tile_world.inverse();
  for (const Eigen::Vector3f& c : s.tile.groups.centres) s.centres_tile.push_back(c / norm.scale);

  CorrespondenceOptions co;
  co.stride = config.patch_stride;
  co.fine_stride = config.fine_stride;
  s.visible = group_correspondences(s.centres_tile, s.K, s.T_cam_tile, co, depth ? &net_depth : nullptr);
  s.in_frustum.assign(s.centres_tile.size(), 0);
  for (const GroupCorrespondence& g : s.visible) s.in_frustum[g.group] = 1;
  s.gal = gal_masks(PatchGrid::for_image(config.image_width, config.image_height, config.patch_stride), s.K,
                    s.T_cam_tile, s.centres_tile, s.in_frustum);
  return s;
}

}  // namespace trafficloc::train
