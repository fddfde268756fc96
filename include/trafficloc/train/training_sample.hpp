#pragma once
// One image-tile pair prepared for the network and its supervision: the image at the network's
// size (randomly centre-cropped in training, which lengthens the focal), the tile's N points
// normalised to [-1, 1]^3 (randomly rotated about z and shifted in training), their groups,
// and the ground truth the losses need (visible groups with their patches and fine pixels,
// GAL masks). Everything metric lives in the "tile frame": the normalised frame times the tile
// half-size, so projections and GAL thresholds stay in metres.
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/camera.hpp"
#include "trafficloc/geometry/correspondences.hpp"
#include "trafficloc/geometry/gal_masks.hpp"
#include "trafficloc/geometry/point_cloud.hpp"
#include "trafficloc/geometry/tiling.hpp"
#include "trafficloc/io/image.hpp"
#include "trafficloc/model/config.hpp"
#include "trafficloc/model/network_input.hpp"
#include "trafficloc/model/point_encoder.hpp"
#include "trafficloc/train/camera_augmentation.hpp"
#include "trafficloc/train/colour_jitter.hpp"

namespace trafficloc::train {

struct SampleOptions {
  bool augment = true;
  double min_crop_scale = 0.7;  // centre crop side / image side ~ U[min, 1]
  double max_rotation_deg = 360;
  double max_shift = 0.1;  // normalised units
  bool colour_jitter = true;  // with augment
  ColourJitterOptions colour;
  bool camera_effects = false;  // with augment: random blur, noise and JPEG (beyond the paper)
  CameraAugmentationOptions camera;
};

struct TrainingSample {
  RgbImage image;            // network input size
  Intrinsics K;              // of `image`
  Pose T_cam_tile;           // camera pose in the tile frame
  float tile_scale = 1;      // normalised = tile frame * tile_scale
  model::TileInput tile;
  std::vector<Eigen::Vector3f> centres_tile;       // group centres in the tile frame (m)
  std::vector<GroupCorrespondence> visible;         // visible centres (ground truth)
  std::vector<std::int8_t> in_frustum;              // per group: 1 visible, 0 not
  GalMasks gal;
};

// image/depth: the camera's image (depth may be empty: no occlusion test), K its intrinsics,
// T_cam_world its pose; tile: the map tile (indices into map).
TrainingSample make_training_sample(const model::ModelConfig& config, const RgbImage& image,
                                    const DepthMap* depth, const Intrinsics& K, const Pose& T_cam_world,
                                    const PointCloud& map, const Tile& tile, const SampleOptions& options,
                                    std::uint64_t seed);

}  // namespace trafficloc::train
