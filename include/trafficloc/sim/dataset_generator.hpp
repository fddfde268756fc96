#pragma once
// The synthetic dataset generator: presets that follow the paper's Carla Intersection protocol
// ("paper": 75 intersections in 8 world styles) or a few small intersections ("small"), and the
// generation of a dataset folder in the documented format, resumable and deterministic.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "trafficloc/geometry/tiling.hpp"
#include "trafficloc/io/dataset_format.hpp"
#include "trafficloc/sim/capture_protocol.hpp"
#include "trafficloc/sim/lidar.hpp"
#include "trafficloc/sim/tile_association.hpp"

namespace trafficloc::sim {

// Bumped whenever the generated content for a given seed changes.
inline constexpr const char* kGeneratorVersion = "1.0.0";

struct IntersectionSpec {
  std::string name;   // folder name, e.g. "city_03"
  std::string style;  // a world_styles() name
  std::string role;   // train | test | test_unseen
  std::vector<Split> splits;
  std::uint64_t seed = 0;
};

struct GeneratorSettings {
  std::string preset = "small";
  std::uint64_t seed = 1;
  int width = 512, height = 288;
  double hfov_deg = 90.0;
  CaptureProtocol protocol;
  LidarSettings lidar;
  float drive_reach = 60.f;   // the map drive goes this far out along every road (m)
  float crop_half_xy = 50.f;  // 100 x 100 m around the centre
  float crop_z_min = -5.f, crop_z_max = 45.f;  // 50 m, from just below the road
  float voxel = 0.2f;
  TilingOptions tiling;
  AssociationOptions association;
  bool depth = true;
  std::string look = "clear";  // a looks() name (look.hpp): lighting and camera effects
  int threads = 2;
  std::vector<IntersectionSpec> intersections;
};

// "paper" or "small". Throws trafficloc::Error for an unknown preset.
GeneratorSettings preset_settings(const std::string& preset, std::uint64_t seed);
// The settings as JSON text (stored in dataset.json; a resume must find the same).
std::string settings_json(const GeneratorSettings& settings);
// Number of images the settings produce.
std::size_t total_images(const GeneratorSettings& settings);

struct GenerationProgress {
  int intersections_done = 0, intersections_total = 0;
  std::size_t images_done = 0, images_total = 0;  // counting skipped intersections as done
  double elapsed_s = 0, images_per_s = 0, eta_s = 0;
  std::string current;
};

struct GenerateOptions {
  bool overwrite = false;  // remove an existing dataset folder first
  bool resume = false;     // keep finished intersections of an existing dataset with the same settings
  int max_intersections = -1;  // stop after generating this many (the rest can be resumed)
  std::vector<std::string> only;  // generate only these intersections (empty: all)
  std::function<void(const GenerationProgress&)> progress;
};

struct GenerationReport {
  int generated = 0, skipped = 0;
  std::size_t images = 0;
  std::size_t lidar_rays = 0, map_points = 0;
  double seconds = 0, lidar_seconds = 0, render_seconds = 0;
  std::uintmax_t bytes = 0;  // size of the dataset folder
};

// Writes the dataset into `root`. Refuses (trafficloc::Error) to touch an existing non-empty
// folder unless overwrite or resume is set.
GenerationReport generate_dataset(const std::string& root, const GeneratorSettings& settings,
                                  const GenerateOptions& options = {});

struct IntersectionTiming {
  double lidar_seconds = 0, render_seconds = 0;
  std::size_t lidar_rays = 0;
};

// Generates one intersection into `folder` (created) and returns its record, which is also
// written as folder/intersection.json (last, so a complete record marks a finished folder).
io::IntersectionRecord generate_intersection(const std::string& folder, const IntersectionSpec& spec,
                                             const GeneratorSettings& settings,
                                             IntersectionTiming* timing = nullptr,
                                             const std::function<void()>& image_done = {});

}  // namespace trafficloc::sim
