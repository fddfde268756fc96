#include "trafficloc/io/dataset.hpp"

#include <filesystem>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/point_cloud_io.hpp"

namespace trafficloc::io {

namespace fs = std::filesystem;

std::string capture_split_of(const std::string& evaluation_split) {
  TL_CHECK(!evaluation_split.empty(), "empty evaluation split name");
  if (evaluation_split == "T1-T7" || evaluation_split == "T10") return "test";
  if (evaluation_split == "T1-T7_hard") return "test_hard";
  return evaluation_split;  // "train", and a dataset's own split names
}

std::vector<std::size_t> images_of_split(const IntersectionRecord& record, const std::string& capture_split) {
  TL_CHECK(!capture_split.empty(), "empty capture split name");
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < record.images.size(); ++i)
    if (record.images[i].split == capture_split) out.push_back(i);
  return out;
}

Dataset::Dataset(std::string root) : root_(std::move(root)) {
  const fs::path index = fs::path(root_) / "dataset.json";
  TL_CHECK(fs::exists(index), "no dataset at " << root_ << " (dataset.json is missing)");
  index_ = read_dataset_index(index.string());
}

std::string Dataset::folder(const std::string& name) const { return (fs::path(root_) / name).string(); }

IntersectionRecord Dataset::intersection(const std::string& name) const {
  const fs::path p = fs::path(folder(name)) / "intersection.json";
  TL_CHECK(fs::exists(p), "intersection " << name << " is not complete (" << p.string() << " is missing)");
  return read_intersection_record(p.string());
}

PointCloud Dataset::map(const IntersectionRecord& r) const {
  return read_point_cloud((fs::path(folder(r.name)) / r.map).string());
}

RgbImage Dataset::image(const IntersectionRecord& r, std::size_t i) const {
  TL_CHECK(i < r.images.size(), "image " << i << " of " << r.name << " does not exist");
  return read_png((fs::path(folder(r.name)) / r.images[i].image).string());
}

DepthMap Dataset::depth(const IntersectionRecord& r, std::size_t i) const {
  TL_CHECK(i < r.images.size(), "image " << i << " of " << r.name << " does not exist");
  TL_CHECK(!r.images[i].depth.empty(), "image " << i << " (" << r.images[i].image << ") of " << r.name
                                                << " has no depth image (its depth is empty)");
  return read_depth_png((fs::path(folder(r.name)) / r.images[i].depth).string());
}

}  // namespace trafficloc::io
