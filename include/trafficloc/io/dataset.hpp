#pragma once
// Reading a generated dataset: the index, each intersection's record, map, images and depth.
#include <string>

#include "trafficloc/geometry/point_cloud.hpp"
#include "trafficloc/geometry/projection.hpp"
#include "trafficloc/io/dataset_format.hpp"
#include "trafficloc/io/image.hpp"

namespace trafficloc::io {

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
