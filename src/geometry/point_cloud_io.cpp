// Point cloud files through PCL. This is one of the two translation units of the module that
// include PCL's heavy headers (with voxel_downsample.cpp).
#include "trafficloc/geometry/point_cloud_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "trafficloc/core/error.hpp"

namespace trafficloc {
namespace {

enum class CloudFormat { pcd, ply };

CloudFormat format_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") return CloudFormat::pcd;
  if (ext == ".ply") return CloudFormat::ply;
  throw Error("point cloud '" + path + "': unknown extension '" + ext +
              "' (expected .pcd or .ply)");
}

bool has_field(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return pcl::getFieldIndex(blob, name) >= 0;
}

template <typename PointT>
void append_points(const pcl::PCLPointCloud2& blob, bool with_intensity,
                   const PointCloudReadOptions& options, const std::string& path,
                   PointCloud& out, PointCloudReadReport& report) {
  pcl::PointCloud<PointT> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  report.points_in_file = cloud.size();
  out.xyz.reserve(cloud.size());
  if (with_intensity) out.intensity.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      TL_CHECK(options.drop_non_finite, "point cloud '" << path << "': point " << i
                                                        << " has a non-finite coordinate ("
                                                        << p.x << ", " << p.y << ", " << p.z
                                                        << ")");
      ++report.dropped_non_finite;
      continue;
    }
    out.xyz.emplace_back(p.x, p.y, p.z);
    if constexpr (std::is_same_v<PointT, pcl::PointXYZI>) {
      if (with_intensity) out.intensity.push_back(p.intensity);
    }
  }
}

}  // namespace

PointCloud read_point_cloud(const std::string& path) {
  return read_point_cloud(path, PointCloudReadOptions{}, nullptr);
}

PointCloud read_point_cloud(const std::string& path, const PointCloudReadOptions& options,
                            PointCloudReadReport* report) {
  const CloudFormat format = format_of(path);
  std::error_code ec;
  TL_CHECK(std::filesystem::is_regular_file(path, ec),
           "point cloud '" << path << "': no such file");

  pcl::PCLPointCloud2 blob;
  int rc = -1;
  if (format == CloudFormat::pcd) {
    pcl::PCDReader reader;
    rc = reader.read(path, blob);
  } else {
    pcl::PLYReader reader;
    rc = reader.read(path, blob);
  }
  TL_CHECK(rc >= 0, "point cloud '" << path << "': cannot parse the file");
  TL_CHECK(has_field(blob, "x") && has_field(blob, "y") && has_field(blob, "z"),
           "point cloud '" << path << "': the file has no x, y, z fields");
  TL_CHECK(std::size_t(blob.width) * blob.height > 0,
           "point cloud '" << path << "': the file has no points");

  PointCloudReadReport local_report;
  PointCloud out;
  const bool with_intensity = has_field(blob, "intensity");
  if (with_intensity)
    append_points<pcl::PointXYZI>(blob, true, options, path, out, local_report);
  else
    append_points<pcl::PointXYZ>(blob, false, options, path, out, local_report);
  TL_CHECK(!out.empty(), "point cloud '" << path << "': no finite points ("
                                         << local_report.dropped_non_finite << " dropped)");
  if (report) *report = local_report;
  return out;
}

void write_point_cloud(const std::string& path, const PointCloud& cloud, bool binary) {
  const CloudFormat format = format_of(path);
  TL_CHECK(!cloud.empty(), "point cloud '" << path << "': refusing to write an empty cloud");
  TL_CHECK(!cloud.has_intensity() || cloud.intensity.size() == cloud.size(),
           "point cloud '" << path << "': " << cloud.intensity.size()
                           << " intensities for " << cloud.size() << " points");
  int rc = -1;
  auto save = [&](const auto& pcl_cloud) {
    if (format == CloudFormat::pcd)
      rc = pcl::io::savePCDFile(path, pcl_cloud, binary);
    else
      rc = pcl::io::savePLYFile(path, pcl_cloud, binary);
  };
  if (cloud.has_intensity()) {
    pcl::PointCloud<pcl::PointXYZI> out;
    out.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      out[i].x = cloud.xyz[i].x();
      out[i].y = cloud.xyz[i].y();
      out[i].z = cloud.xyz[i].z();
      out[i].intensity = cloud.intensity[i];
    }
    save(out);
  } else {
    pcl::PointCloud<pcl::PointXYZ> out;
    out.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
      out[i].getVector3fMap() = cloud.xyz[i];
    save(out);
  }
  TL_CHECK(rc >= 0, "point cloud '" << path << "': cannot write the file");
}

}  // namespace trafficloc
