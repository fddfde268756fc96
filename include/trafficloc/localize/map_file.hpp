#pragma once
// The prepared map file (.tlmap): the tiles of a map that a camera can see, already sampled,
// normalised and grouped as the network needs them (PreparedMap), so an edge box localizes from
// a few MiB instead of the city's point cloud and skips the sampling and grouping at start-up.
// It uses the model file's container (nn/model_file.hpp: versioned prelude, JSON header, data,
// checksum; every read validated against the file length) with kind "prepared-map"; the layout
// of its header and records is in docs/model_format.md. Reading also checks what the records
// mean (index ranges, shapes, finite values) and that the file was prepared for the network's
// input (points, groups, k per tile), so a damaged, foreign or mismatched file is a one-line
// trafficloc::Error, never a crash or a silently wrong pose.
#include <optional>
#include <string>

#include "trafficloc/localize/localizer.hpp"
#include "trafficloc/model/config.hpp"

namespace trafficloc::localize {

inline constexpr const char* kPreparedMapKind = "prepared-map";

struct PreparedMapInfo {
  int points = 0, groups = 0, knn = 0;  // the network input the tiles were prepared for
  MapOptions options;                   // tiling, prior, seed used
  std::string source;                   // the map file it was prepared from (informational)
  std::size_t tiles = 0;
};

// Atomic write (a temporary file renamed into place; the old file is kept on failure).
void write_prepared_map(const std::string& path, const PreparedMap& map, const model::ModelConfig& config,
                        const MapOptions& options, const std::string& source);

// Throws trafficloc::Error for a damaged or foreign file, or one prepared for another network
// input than `config`'s.
PreparedMap read_prepared_map(const std::string& path, const model::ModelConfig& config,
                              PreparedMapInfo* info = nullptr);

// The tiles of `map` whose centre lies within `radius` metres (xy) of `prior`; throws
// trafficloc::Error when none does.
PreparedMap tiles_near(PreparedMap map, const Eigen::Vector2d& prior, double radius);

// The tiles' sampled points in world coordinates (what a prepared map keeps of the cloud:
// enough to draw the overlay picture).
PointCloud prepared_points(const PreparedMap& map);

// Whether the file starts like a trafficloc container (the model-file magic): such a --map is
// read as a prepared map, anything else as a point cloud.
bool looks_like_prepared_map(const std::string& path);

}  // namespace trafficloc::localize
