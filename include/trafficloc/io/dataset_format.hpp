#pragma once
// The trafficloc dataset format (docs/dataset_format.md): a top-level dataset.json listing the
// styles, intersections and splits, and per intersection a folder with the map (binary PCD),
// the images (PNG), depth images (16-bit PNG, mm) and intersection.json with every image's
// intrinsics and pose and the map tiles with their associated images. Readers check the format
// version and throw trafficloc::Error for missing or malformed fields. Only what localization
// and evaluation need is required (docs/dataset_format.md, "Datasets from other tools"); the
// generator's other fields may be absent and then read as the defaults noted below.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "trafficloc/geometry/camera.hpp"

namespace trafficloc::io {

constexpr int kDatasetFormatVersion = 1;

struct ImageRecord {
  std::string image;      // path relative to the intersection folder
  std::string depth;      // idem; empty if the dataset has no depth (the default)
  std::string split;      // train | test | test_hard, or a dataset's own split name
  int index = 0;          // within its split (default: position among its split's images)
  int capture_group = 0;  // images taken at the same moment share the dynamic objects (default: index)
  Intrinsics K;
  Pose T_cam_world;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // default: the centre of T_cam_world
  // Defaults: position z, and the yaw and pitch of the viewing direction.
  double height = 0, yaw_deg = 0, pitch_deg = 0;
};

struct TileRecord {
  int index = 0;
  Eigen::Vector3f min_corner = Eigen::Vector3f::Zero();
  float size = 0;
  std::size_t points = 0;
  std::vector<int> images;        // indices into IntersectionRecord::images
  std::vector<double> fractions;  // share of the tile's points inside each of those images
};

struct IntersectionRecord {
  int format_version = kDatasetFormatVersion;
  std::string name, style;
  bool style_seen = true;
  std::string role;  // train | test | test_unseen
  std::uint64_t seed = 0;
  std::string map = "map.pcd";
  std::size_t map_points = 0;
  Eigen::Vector3f crop_min = Eigen::Vector3f::Zero(), crop_max = Eigen::Vector3f::Zero();
  float voxel_size = 0.2f;
  std::size_t lidar_rays = 0, lidar_returns = 0;
  double lidar_drive_m = 0;
  std::vector<ImageRecord> images;
  std::vector<TileRecord> tiles;  // empty when absent (training needs them, evaluation not)
};

struct DatasetEntry {
  std::string name, style, role;
  std::vector<std::string> splits;
  std::size_t images = 0;
};

struct DatasetIndex {
  int format_version = kDatasetFormatVersion;
  std::string generator = "trafficloc synth";
  std::string generator_version;
  std::string preset;
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, bool>> styles;  // name, seen
  std::vector<DatasetEntry> intersections;
  // Evaluation splits -> intersection names: the generator's "train", "T1-T7", "T1-T7_hard",
  // "T10", or any names of a dataset made by another tool.
  std::map<std::string, std::vector<std::string>> splits;
  std::string settings_json;  // the generator settings, compared on resume
};

void write_dataset_index(const std::string& path, const DatasetIndex& index);
DatasetIndex read_dataset_index(const std::string& path);
void write_intersection_record(const std::string& path, const IntersectionRecord& record);
IntersectionRecord read_intersection_record(const std::string& path);

}  // namespace trafficloc::io
