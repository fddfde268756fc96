// PCL's farthest point sampling, kept as the benchmark's baseline and a test reference.
#include <pcl/filters/farthest_point_sampling.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/fps.hpp"

namespace trafficloc {

std::vector<std::uint32_t> farthest_point_sampling_pcl(const std::vector<Eigen::Vector3f>& points,
                                                       std::size_t m, unsigned seed) {
  TL_CHECK(m > 0 && m <= points.size(), "farthest_point_sampling_pcl: asked for "
                                            << m << " of " << points.size() << " points");
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) (*cloud)[i].getVector3fMap() = points[i];
  pcl::FarthestPointSampling<pcl::PointXYZ> fps;
  fps.setInputCloud(cloud);
  fps.setSample(static_cast<unsigned>(m));
  fps.setSeed(seed);
  pcl::Indices indices;
  fps.filter(indices);
  return {indices.begin(), indices.end()};
}

}  // namespace trafficloc
