// Seeds of the data-file targets: point clouds, images, dataset JSON.
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "seed_util.hpp"
#include "seeds.hpp"
#include "trafficloc/geometry/point_cloud_io.hpp"
#include "trafficloc/io/dataset_format.hpp"
#include "trafficloc/io/image.hpp"

namespace trafficloc::fuzz {
namespace {

using namespace seed_util;

PointCloud sample_cloud(bool intensity) {
  PointCloud c;
  for (int i = 0; i < 6; ++i) {
    c.xyz.emplace_back(0.5f * i - 1.f, 2.f - 0.25f * i, 0.125f * i * i);
    if (intensity) c.intensity.push_back(0.1f * i);
  }
  return c;
}

Bytes cloud_file(const fs::path& work, const std::string& name, bool intensity, bool binary) {
  const fs::path p = work / name;
  write_point_cloud(p.string(), sample_cloud(intensity), binary);
  return read_bytes(p);
}

std::vector<Seed> pcd_seeds(const fs::path& work) {
  std::vector<Seed> s;
  const Bytes bin = cloud_file(work, "a.pcd", true, true);
  s.push_back({"binary_xyzi.pcd", bin});
  s.push_back({"binary_xyz.pcd", cloud_file(work, "b.pcd", false, true)});
  const Bytes ascii = cloud_file(work, "c.pcd", true, false);
  s.push_back({"ascii_xyzi.pcd", ascii});
  {
    pcl::PointCloud<pcl::PointXYZI> c;
    const PointCloud src = sample_cloud(true);
    for (std::size_t i = 0; i < src.size(); ++i) {
      pcl::PointXYZI q;
      q.x = src.xyz[i].x(), q.y = src.xyz[i].y(), q.z = src.xyz[i].z(), q.intensity = src.intensity[i];
      c.push_back(q);
    }
    const fs::path p = work / "d.pcd";
    if (pcl::io::savePCDFileBinaryCompressed(p.string(), c) < 0) throw std::runtime_error("seeds: cannot write " + p.string());
    s.push_back({"compressed_xyzi.pcd", read_bytes(p)});
  }
  s.push_back({"broken_blank_line.pcd", replaced(bin, "FIELDS", "   \nFIELDS"), false});  // crashed PCL
  s.push_back({"broken_truncated.pcd", truncated(bin, 5), false});
  // 2^32 x 2^32 points: the count wraps to 0 in 64 bits.
  s.push_back({"broken_huge.pcd",
               replaced(replaced(replaced(bin, "WIDTH 6", "WIDTH 4294967296"), "HEIGHT 1", "HEIGHT 4294967296"),
                        "POINTS 6", "POINTS 0"),
               false});
  s.push_back({"broken_points.pcd", replaced(bin, "POINTS 6", "POINTS 7"), false});
  s.push_back({"broken_fields.pcd", replaced(bin, "FIELDS x y z", "FIELDS a b c"), false});
  s.push_back({"broken_text.pcd", text_bytes("this is not a point cloud\n"), false});
  s.push_back({"broken_empty.pcd", {}, false});
  // A NaN coordinate: an error unless the caller asks to drop such points.
  const std::string a = bytes_text(ascii);
  s.push_back({"broken_nan.pcd", text_bytes(a.substr(0, a.rfind('\n', a.size() - 2) + 1) + "nan 0 0 0.5\n"), false});
  return s;
}

std::vector<Seed> ply_seeds(const fs::path& work) {
  std::vector<Seed> s;
  const Bytes bin = cloud_file(work, "a.ply", true, true);
  s.push_back({"binary_xyzi.ply", bin});
  s.push_back({"ascii_xyz.ply", cloud_file(work, "b.ply", false, false)});
  s.push_back({"ascii_xyzi.ply", cloud_file(work, "c.ply", true, false)});
  s.push_back({"broken_truncated.ply", truncated(bin, 7), false});
  s.push_back({"broken_count.ply", replaced(bin, "element vertex 6", "element vertex 60"), false});
  s.push_back({"broken_magic.ply", replaced(bin, "ply", "plx"), false});
  s.push_back({"broken_huge_count.ply", replaced(bin, "element vertex 6", "element vertex 18446744073709551615"), false});
  return s;
}

RgbImage sample_image(int w, int h) {
  RgbImage im(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      std::uint8_t* p = im.at(u, v);
      p[0] = std::uint8_t(u * 31), p[1] = std::uint8_t(v * 47), p[2] = std::uint8_t((u + v) * 13);
    }
  return im;
}

std::vector<Seed> image_seeds(const fs::path& work) {
  std::vector<Seed> s;
  const fs::path rgb = work / "rgb.png", depth = work / "depth.png", jpg = work / "photo.jpg", grey = work / "grey.png";
  write_png(rgb.string(), sample_image(7, 5));
  DepthMap d;
  d.width = 6, d.height = 4;
  for (int i = 0; i < 24; ++i) d.depth.push_back(i % 5 == 0 ? 0.f : 0.5f * i);
  write_depth_png(depth.string(), d);
  {
    const RgbImage im = sample_image(16, 8);
    cv::Mat m(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.rgb.data()));
    if (!cv::imwrite(jpg.string(), m, {cv::IMWRITE_JPEG_QUALITY, 80})) throw std::runtime_error("seeds: jpeg");
    cv::Mat g(3, 5, CV_8UC1);
    for (int i = 0; i < 15; ++i) g.data[i] = std::uint8_t(i * 17);
    if (!cv::imwrite(grey.string(), g)) throw std::runtime_error("seeds: grey png");
  }
  const Bytes png = read_bytes(rgb);
  s.push_back({"rgb.png", png});
  s.push_back({"depth.png", read_bytes(depth)});
  s.push_back({"photo.jpg", read_bytes(jpg)});
  s.push_back({"grey.png", read_bytes(grey)});
  s.push_back({"broken_signature.png", Bytes(png.begin() + 1, png.end()), false});
  s.push_back({"broken_header_only.png", Bytes(png.begin(), png.begin() + 33), false});
  s.push_back({"broken_text.png", text_bytes("GIF89a? no, text\n"), false});
  return s;
}

io::IntersectionRecord sample_record() {
  io::IntersectionRecord r;
  r.name = "city_01";
  r.style = "city";
  r.role = "test";
  r.seed = 0x0123456789abcdefull;
  r.map_points = 4096;
  r.crop_min = {-40, -40, -3};
  r.crop_max = {40, 40, 30};
  r.lidar_rays = 1000, r.lidar_returns = 900, r.lidar_drive_m = 120.5;
  for (int i = 0; i < 2; ++i) {
    io::ImageRecord im;
    im.image = "images/test_000" + std::to_string(i) + ".png";
    im.depth = "depth/test_000" + std::to_string(i) + ".png";
    im.split = "test";
    im.index = i;
    im.capture_group = 0;
    im.K = Intrinsics::from_hfov(512, 288, M_PI / 2);
    im.T_cam_world.R = Eigen::AngleAxisd(0.4 * i + 0.2, Eigen::Vector3d(0.1, -0.3, 1).normalized()).toRotationMatrix();
    im.T_cam_world.t = Eigen::Vector3d(1.5, -2.0 * i, 6.25);
    im.position = im.T_cam_world.centre();
    im.height = 6, im.yaw_deg = 30.0 * i, im.pitch_deg = 12;
    r.images.push_back(im);
  }
  io::TileRecord t;
  t.index = 0, t.min_corner = {-40, -40, 0}, t.size = 40, t.points = 2048, t.images = {0, 1}, t.fractions = {0.5, 0.25};
  r.tiles.push_back(t);
  return r;
}

std::vector<Seed> dataset_seeds(const fs::path& work) {
  std::vector<Seed> s;
  io::DatasetIndex idx;
  idx.generator_version = "0.1.0";
  idx.preset = "small";
  idx.seed = 7;
  idx.styles = {{"city", true}, {"village", false}};
  idx.intersections = {{"city_01", "city", "test", {"test", "test_hard"}, 2}, {"village_01", "village", "train", {"train"}, 4}};
  idx.splits["T1-T7"] = {"city_01"};
  idx.splits["train"] = {"village_01"};
  idx.settings_json = R"({"preset":"small","images":2})";
  const fs::path index = work / "dataset.json", record = work / "intersection.json";
  io::write_dataset_index(index.string(), idx);
  io::write_intersection_record(record.string(), sample_record());
  const Bytes ib = read_bytes(index), rb = read_bytes(record);
  s.push_back({"dataset.json", ib});
  s.push_back({"intersection.json", rb});
  s.push_back({"broken_version.json", replaced(ib, "\"format_version\": 1", "\"format_version\": 99"), false});
  {
    io::IntersectionRecord r = sample_record();
    r.images[1].position += Eigen::Vector3d(0, 0, 0.5);  // not the centre of its pose
    io::write_intersection_record(record.string(), r);
    s.push_back({"broken_position.json", read_bytes(record), false});
  }
  s.push_back({"broken_truncated.json", truncated(rb, rb.size() / 2), false});
  s.push_back({"broken_types.json", replaced(rb, "\"crop_min\": [", "\"crop_min\": [\"x\","), false});
  s.push_back({"broken_range.json", replaced(rb, "\"capture_group\": 0", "\"capture_group\": 1e20"), false});
  s.push_back({"broken_negative.json", replaced(rb, "\"points\": 4096", "\"points\": -4096.5"), false});
  // A dataset from another tool: only the required fields, its own split name.
  const std::string pose = "[[1, 0, 0, 0], [0, 0, -1, 6], [0, 1, 0, 2], [0, 0, 0, 1]]";
  const std::string foreign =
      R"({"format_version": 1, "name": "harbour_cam", "map": {"file": "map.ply"}, "images": [{"image": "a.png",)"
      R"( "split": "harbour", "intrinsics": {"fx": 100, "fy": 100, "cx": 63.5, "cy": 35.5, "width": 128,)"
      R"( "height": 72}, "T_cam_world": )" +
      pose + "}]}";
  s.push_back({"foreign_intersection.json", text_bytes(foreign)});
  s.push_back(
      {"foreign_dataset.json",
       text_bytes(
           R"({"format_version": 1, "intersections": [{"name": "harbour_cam"}], "splits": {"harbour": ["harbour_cam"]}})")});
  s.push_back(
      {"broken_foreign_depth.json", replaced(text_bytes(foreign), "\"split\"", "\"depth\": 5, \"split\""), false});
  return s;
}

}  // namespace

std::vector<Seed> make_file_seeds(const std::string& target, const std::string& work_dir) {
  const fs::path work = fs::path(work_dir) / ("seeds-" + target);
  fs::create_directories(work);
  std::vector<Seed> s;
  if (target == "pcd") s = pcd_seeds(work);
  else if (target == "ply") s = ply_seeds(work);
  else if (target == "image") s = image_seeds(work);
  else if (target == "dataset_json") s = dataset_seeds(work);
  else throw std::invalid_argument("unknown fuzz target '" + target + "'");
  fs::remove_all(work);
  return s;
}

}  // namespace trafficloc::fuzz
