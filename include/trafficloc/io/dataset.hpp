#pragma once
// Reading a dataset (generated or from another tool): the index, each intersection's record, map, images and depth.
#include <string>
#include <vector>

#include "trafficloc/geometry/point_cloud.hpp"
#include "trafficloc/geometry/projection.hpp"
#include "trafficloc/io/dataset_format.hpp"
#include "trafficloc/io/image.hpp"

namespace trafficloc::io {

// The capture split of the images an evaluation split uses. The generator's names map to its
// capture splits: "train" -> train, "T1-T7" and "T10" -> test, "T1-T7_hard" -> test_hard; any
// other name is its own capture split (the images whose `split` is that name), as datasets
// made by other tools use it. Throws trafficloc::Error for an empty name.
std::string capture_split_of(const std::string& evaluation_split);

// Indices of the record's images of one capture split (any non-empty name), ascending.
std::vector<std::size_t> images_of_split(const IntersectionRecord& record, const std::string& capture_split);

class Dataset {
 public:
  // Opens root/dataset.json. Throws trafficloc::Error if it is missing or malformed.
  explicit Dataset(std::string root);

  const DatasetIndex& index() const { return index_; }
  const std::string& root() const { return root_; }
  std::string folder(const std::string& intersection) const;

  IntersectionRecord intersection(const std::string& name) const;
  PointCloud map(const IntersectionRecord& record) const;
  RgbImage image(const IntersectionRecord& record, std::size_t i) const;
  DepthMap depth(const IntersectionRecord& record, std::size_t i) const;

 private:
  std::string root_;
  DatasetIndex index_;
};

}  // namespace trafficloc::io
