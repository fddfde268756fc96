// Point cloud files through PCL. This is one of the two translation units of the module that
// include PCL's heavy headers (with voxel_downsample.cpp).
#include "trafficloc/geometry/point_cloud_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>

#include "point_cloud_header.hpp"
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

// Reads field `f` of point `i` as a float whatever its stored type (maps are often written
// with double coordinates or 8-bit intensities; pcl::fromPCLPointCloud2 only copies fields of
// the exact type and would leave such fields zero).
float field_value(const pcl::PCLPointCloud2& blob, const pcl::PCLPointField& f, std::size_t i) {
  const std::size_t row = i / blob.width, col = i % blob.width;
  const std::uint8_t* p = blob.data.data() + row * blob.row_step + col * blob.point_step + f.offset;
  auto load = [p](auto tag) {
    decltype(tag) v;
    std::memcpy(&v, p, sizeof v);
    return static_cast<float>(v);
  };
  switch (f.datatype) {
    case pcl::PCLPointField::INT8: return load(std::int8_t{});
    case pcl::PCLPointField::UINT8: return load(std::uint8_t{});
    case pcl::PCLPointField::INT16: return load(std::int16_t{});
    case pcl::PCLPointField::UINT16: return load(std::uint16_t{});
    case pcl::PCLPointField::INT32: return load(std::int32_t{});
    case pcl::PCLPointField::UINT32: return load(std::uint32_t{});
    case pcl::PCLPointField::FLOAT32: return load(float{});
    case pcl::PCLPointField::FLOAT64: return load(double{});
    default: throw Error("point cloud: field '" + f.name + "' has an unsupported type");
  }
}

const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields)
    if (f.name == name) return &f;
  return nullptr;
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

  // PCL trusts headers and crashes on files that are not what they claim: check them first.
  if (format == CloudFormat::pcd) check_pcd_header(path);
  else check_ply_header(path);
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
  const pcl::PCLPointField* fx = find_field(blob, "x");
  const pcl::PCLPointField* fy = find_field(blob, "y");
  const pcl::PCLPointField* fz = find_field(blob, "z");
  const pcl::PCLPointField* fi = find_field(blob, "intensity");
  TL_CHECK(fx && fy && fz, "point cloud '" << path << "': the file has no x, y, z fields");
  const std::size_t n = std::size_t(blob.width) * blob.height;
  TL_CHECK(n > 0, "point cloud '" << path << "': the file has no points");
  TL_CHECK(blob.data.size() >= (blob.height - 1) * std::size_t(blob.row_step) +
                                   std::size_t(blob.width) * blob.point_step,
           "point cloud '" << path << "': the file is truncated");

  PointCloudReadReport local_report;
  local_report.points_in_file = n;
  PointCloud out;
  out.xyz.reserve(n);
  if (fi) out.intensity.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p(field_value(blob, *fx, i), field_value(blob, *fy, i),
                            field_value(blob, *fz, i));
    if (!p.allFinite()) {
      TL_CHECK(options.drop_non_finite, "point cloud '" << path << "': point " << i
                                                        << " has a non-finite coordinate ("
                                                        << p.x() << ", " << p.y() << ", "
                                                        << p.z() << ")");
      ++local_report.dropped_non_finite;
      continue;
    }
    out.xyz.push_back(p);
    if (fi) out.intensity.push_back(field_value(blob, *fi, i));
  }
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
