#pragma once
// Two evaluations of the same images side by side (`eval`'s images_<split>.csv files): how far a
// change (fp16 storage, another RANSAC seed, another model) moves a split's registration recall
// and median errors, and each image's errors. The back-end turns a slightly different match set
// into a consensus a few tenths of a degree away, so the change of a split's median is noisy:
// a paired bootstrap over the images gives its 95 % interval, and the per-image changes say
// whether the change has a direction.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "trafficloc/pose/metrics.hpp"

namespace trafficloc::localize {

// One row of an images_<split>.csv: the image and its errors (nullopt: no pose).
struct ImageErrorRow {
  std::string intersection;
  int image = 0;
  std::optional<PoseErrors> errors;  // rre_euler_deg, rre_geodesic_deg, rte_m, centre_error_m
};

// Reads the columns it needs by name (intersection, image, ok, rre_euler_deg, rre_geodesic_deg,
// rte_m, centre_error_m). Throws trafficloc::Error naming the file and line for a missing file
// or column, a row with fewer fields than the header, a malformed or non-finite number, or an
// image listed twice.
std::vector<ImageErrorRow> read_image_errors_csv(const std::string& path);

// A split's median of one error, in each run, its change (b - a) and the 95 % interval of the
// change (percentiles 2.5 and 97.5 over bootstrap resamples of the images, the same images in
// both runs of a resample). Medians are over the images with a pose in that run, as eval's.
struct MedianChange {
  double a = 0, b = 0, change = 0, low = 0, high = 0;
};

// Per image, over the images with a pose in both runs: the median of the signed change (b - a)
// and of its size.
struct PerImageChange {
  double signed_median = 0, size_median = 0;
};

struct EvalComparison {
  int images = 0;                     // in both runs
  int only_in_a = 0, only_in_b = 0;   // listed by one run only (left out of everything below)
  double recall_a = 0, recall_b = 0;  // registration recall over the common images
  int registered_only_a = 0, registered_only_b = 0;
  MedianChange rre, rte;  // rre_euler_deg, rte_m
  int with_pose_in_both = 0;
  PerImageChange rre_per_image, rte_per_image;
  int better = 0, worse = 0, unchanged = 0;  // by RRE, images with a pose in both
};

struct ComparisonOptions {
  int bootstrap_samples = 2000;
  std::uint64_t seed = 1;
  RecallThresholds thresholds = {};
  // Per-image changes at most this (deg and m) count as unchanged (the CSVs keep 6 digits).
  double unchanged_tolerance = 1e-4;
};

// Throws trafficloc::Error when the runs have no image in common or bootstrap_samples < 1.
EvalComparison compare_evaluations(const std::vector<ImageErrorRow>& a, const std::vector<ImageErrorRow>& b,
                                   const ComparisonOptions& options = {});

}  // namespace trafficloc::localize
