// Fuzz entries of the data files: map point clouds, images, dataset JSON.
#include "entry_support.hpp"
#include "fuzz_entries.hpp"
#include "trafficloc/geometry/point_cloud_io.hpp"
#include "trafficloc/io/dataset_format.hpp"
#include "trafficloc/io/image.hpp"

namespace trafficloc::fuzz {

bool parse_pcd(const std::uint8_t* data, std::size_t size) {
  const std::string path = write_file("map.pcd", data, size);
  return guarded([&] { (void)read_point_cloud(path); });
}

bool parse_ply(const std::uint8_t* data, std::size_t size) {
  const std::string path = write_file("map.ply", data, size);
  return guarded([&] { (void)read_point_cloud(path); });
}

bool parse_image(const std::uint8_t* data, std::size_t size) {
  const std::string path = write_file("image.png", data, size);
  const bool rgb = guarded([&] { (void)read_png(path); });
  const std::string rgb_error = g_last_error;
  const bool depth = guarded([&] { (void)read_depth_png(path); });
  if (rgb || depth) g_last_error.clear();
  else g_last_error = rgb_error;
  return rgb || depth;
}

bool parse_dataset_json(const std::uint8_t* data, std::size_t size) {
  const std::string index = write_file("dataset.json", data, size);
  const std::string record = write_file("intersection.json", data, size);
  const bool a = guarded([&] { (void)io::read_dataset_index(index); });
  const std::string index_error = g_last_error;
  const bool b = guarded([&] { (void)io::read_intersection_record(record); });
  if (a || b) g_last_error.clear();
  else g_last_error = index_error;
  return a || b;
}

const std::vector<std::string>& file_target_names() {
  static const std::vector<std::string> names = {"pcd", "ply", "image", "dataset_json"};
  return names;
}

}  // namespace trafficloc::fuzz
