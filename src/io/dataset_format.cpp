#include "trafficloc/io/dataset_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <type_traits>

#include "trafficloc/core/error.hpp"

namespace trafficloc::io {

using nlohmann::json;

namespace {

json pose_json(const Pose& p) {
  const Eigen::Matrix4d m = p.matrix();
  json rows = json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

template <class T>
struct is_number_vector : std::false_type {};
template <class E>
struct is_number_vector<std::vector<E>> : std::bool_constant<std::is_arithmetic_v<E> && !std::is_same_v<E, bool>> {};

// One JSON value as T; false for a number out of T's range, which nlohmann's get<T>() would
// convert with undefined behaviour (get<int>() of 1e20). Other mismatches throw json::exception.
template <class T>
bool value_as(const json& v, T& out) {
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if (!v.is_number()) return false;
    if constexpr (std::is_floating_point_v<T>) {
      const double d = v.get<double>();
      if (!std::isfinite(d) || std::abs(d) > double(std::numeric_limits<T>::max())) return false;
    } else if (v.is_number_unsigned()) {
      if (v.get<std::uint64_t>() > std::uint64_t(std::numeric_limits<T>::max())) return false;
    } else {
      if (!v.is_number_integer()) return false;
      const std::int64_t i = v.get<std::int64_t>();
      if constexpr (std::is_unsigned_v<T>) {
        if (i < 0 || std::uint64_t(i) > std::numeric_limits<T>::max()) return false;
      } else if (i < std::numeric_limits<T>::min() || i > std::numeric_limits<T>::max()) {
        return false;
      }
    }
    out = v.get<T>();
    return true;
  } else if constexpr (is_number_vector<T>::value) {
    if (!v.is_array()) return false;
    out.resize(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!value_as(v[i], out[i])) return false;
    return true;
  } else {
    out = v.get<T>();
    return true;
  }
}

template <class T>
T field(const json& j, const char* key, const std::string& where) {
  TL_CHECK(j.is_object() && j.contains(key), where << ": missing field '" << key << "'");
  try {
    T out{};
    TL_CHECK(value_as(j.at(key), out), where << ": field '" << key << "' has the wrong type or is out of range: "
                                             << j.at(key).dump().substr(0, 60));
    return out;
  } catch (const json::exception& e) {
    TL_CHECK(false, where << ": field '" << key << "' has the wrong type (" << e.what() << ")");
  }
  return T{};
}

// A field that may be absent: `fallback` then, otherwise read and checked as field() does, so a
// present field of the wrong type is still refused.
template <class T>
T optional_field(const json& j, const char* key, const std::string& where, T fallback) {
  if (!j.is_object() || !j.contains(key)) return fallback;
  return field<T>(j, key, where);
}

// A list field: must be a JSON array (iterating another value would visit its members instead).
json array_field(const json& j, const char* key, const std::string& where) {
  json a = field<json>(j, key, where);
  TL_CHECK(a.is_array(), where << ": field '" << key << "' must be an array, got: " << a.dump().substr(0, 60));
  return a;
}

json optional_array_field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) return json::array();
  return array_field(j, key, where);
}

Pose pose_from(const json& j, const std::string& where) {
  TL_CHECK(j.is_array() && j.size() == 4, where << ": T_cam_world must be a 4x4 array");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    TL_CHECK(j[r].is_array() && j[r].size() == 4, where << ": T_cam_world must be a 4x4 array");
    for (int c = 0; c < 4; ++c) {
      TL_CHECK(j[r][c].is_number(), where << ": T_cam_world has a non-number");
      m(r, c) = j[r][c].get<double>();
    }
  }
  // A transposed (column-major) matrix keeps a valid rotation block, so the last row is what
  // tells it apart: it must be exactly [0 0 0 1] (up to rounding).
  TL_CHECK(
      std::abs(m(3, 0)) < 1e-9 && std::abs(m(3, 1)) < 1e-9 && std::abs(m(3, 2)) < 1e-9 && std::abs(m(3, 3) - 1) < 1e-9,
      where << ": T_cam_world's last row is [" << m(3, 0) << " " << m(3, 1) << " " << m(3, 2) << " " << m(3, 3)
            << "], not [0 0 0 1] (a transposed, column-major matrix?)");
  const Pose p = Pose::from_matrix(m);
  TL_CHECK((p.R * p.R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 && p.R.determinant() > 0,
           where << ": T_cam_world's rotation is not a rotation");
  return p;
}

// The recorded camera centre must be the centre of T_cam_world, -R^T t. The generator writes
// both from the same pose with full double precision; 1 mm leaves room for rounded files.
constexpr double kPositionTolerance = 1e-3;  // m

void check_position(const Pose& T, const Eigen::Vector3d& position, const std::string& where) {
  const Eigen::Vector3d c = T.centre();
  const double d = (c - position).norm();
  TL_CHECK(d <= kPositionTolerance,
           where << ": position [" << position.x() << " " << position.y() << " " << position.z() << "] is " << d
                 << " m from the centre of T_cam_world, -R^T t = [" << c.x() << " " << c.y() << " " << c.z() << "]");
}

json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
json vec_json(const Eigen::Vector3f& v) { return {v.x(), v.y(), v.z()}; }

template <class V>
V vec_from(const json& j, const std::string& where) {
  TL_CHECK(j.is_array() && j.size() == 3, where << ": expected a 3-vector");
  V v;
  for (int i = 0; i < 3; ++i)
    TL_CHECK(value_as(j[i], v[i]), where << ": expected a 3-vector of numbers, got " << j.dump().substr(0, 60));
  return v;
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  TL_CHECK(in.good(), "cannot open " << path);
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    TL_CHECK(false, path << ": not valid JSON (" << e.what() << ")");
  }
  return {};
}

void write_json(const std::string& path, const json& j) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    TL_CHECK(out.good(), "cannot write " << tmp);
    out << j.dump(1) << "\n";
    TL_CHECK(out.good(), "cannot write " << tmp);
  }
  // Atomic replace: a reader never sees a half-written index.
  TL_CHECK(std::rename(tmp.c_str(), path.c_str()) == 0, "cannot rename " << tmp << " to " << path);
}

void check_version(const json& j, const std::string& path) {
  const int v = field<int>(j, "format_version", path);
  TL_CHECK(v == kDatasetFormatVersion,
           path << ": dataset format version " << v << ", this build reads version " << kDatasetFormatVersion);
}

}  // namespace

void write_dataset_index(const std::string& path, const DatasetIndex& idx) {
  json j;
  j["format_version"] = idx.format_version;
  j["generator"] = idx.generator;
  j["generator_version"] = idx.generator_version;
  j["preset"] = idx.preset;
  j["seed"] = idx.seed;
  json styles = json::array();
  for (const auto& [name, seen] : idx.styles) styles.push_back({{"name", name}, {"seen", seen}});
  j["styles"] = styles;
  json inter = json::array();
  for (const auto& e : idx.intersections)
    inter.push_back(
        {{"name", e.name}, {"style", e.style}, {"role", e.role}, {"splits", e.splits}, {"images", e.images}});
  j["intersections"] = inter;
  j["splits"] = idx.splits;
  j["settings"] = idx.settings_json.empty() ? json::object() : json::parse(idx.settings_json);
  write_json(path, j);
}

DatasetIndex read_dataset_index(const std::string& path) {
  const json j = read_json(path);
  check_version(j, path);
  // Required: what evaluation needs to find the intersections of a split. The generator's
  // identity and settings are optional, so datasets made by other tools load as well.
  DatasetIndex idx;
  idx.format_version = field<int>(j, "format_version", path);
  idx.generator = optional_field<std::string>(j, "generator", path, "");
  idx.generator_version = optional_field<std::string>(j, "generator_version", path, "");
  idx.preset = optional_field<std::string>(j, "preset", path, "");
  idx.seed = optional_field<std::uint64_t>(j, "seed", path, 0);
  for (const auto& s : optional_array_field(j, "styles", path))
    idx.styles.emplace_back(field<std::string>(s, "name", path), optional_field<bool>(s, "seen", path, true));
  for (const auto& e : array_field(j, "intersections", path)) {
    DatasetEntry d;
    d.name = field<std::string>(e, "name", path);
    d.style = optional_field<std::string>(e, "style", path, "");
    d.role = optional_field<std::string>(e, "role", path, "");
    d.splits = optional_field<std::vector<std::string>>(e, "splits", path, {});
    d.images = optional_field<std::size_t>(e, "images", path, 0);
    idx.intersections.push_back(d);
  }
  idx.splits = field<std::map<std::string, std::vector<std::string>>>(j, "splits", path);
  if (j.contains("settings")) idx.settings_json = j["settings"].dump();
  return idx;
}

void write_intersection_record(const std::string& path, const IntersectionRecord& r) {
  json j;
  j["format_version"] = r.format_version;
  j["name"] = r.name;
  j["style"] = r.style;
  j["style_seen"] = r.style_seen;
  j["role"] = r.role;
  j["seed"] = r.seed;
  j["map"] = {{"file", r.map},
              {"points", r.map_points},
              {"crop_min", vec_json(r.crop_min)},
              {"crop_max", vec_json(r.crop_max)},
              {"voxel_size", r.voxel_size},
              {"lidar_rays", r.lidar_rays},
              {"lidar_returns", r.lidar_returns},
              {"drive_length_m", r.lidar_drive_m}};
  json images = json::array();
  for (const auto& im : r.images) {
    images.push_back({{"image", im.image},
                      {"depth", im.depth},
                      {"split", im.split},
                      {"index", im.index},
                      {"capture_group", im.capture_group},
                      {"intrinsics",
                       {{"fx", im.K.fx},
                        {"fy", im.K.fy},
                        {"cx", im.K.cx},
                        {"cy", im.K.cy},
                        {"width", im.K.width},
                        {"height", im.K.height}}},
                      {"T_cam_world", pose_json(im.T_cam_world)},
                      {"position", vec_json(im.position)},
                      {"height", im.height},
                      {"yaw_deg", im.yaw_deg},
                      {"pitch_deg", im.pitch_deg}});
  }
  j["images"] = images;
  json tiles = json::array();
  for (const auto& t : r.tiles)
    tiles.push_back({{"index", t.index},
                     {"min_corner", vec_json(t.min_corner)},
                     {"size", t.size},
                     {"points", t.points},
                     {"images", t.images},
                     {"fractions", t.fractions}});
  j["tiles"] = tiles;
  write_json(path, j);
}

namespace {

// Yaw (about z from +x, counter-clockwise, in [0, 360)) and downward pitch of the camera's
// viewing direction, the third row of R, as the generator's capture protocol defines them.
void yaw_pitch_of(const Pose& T, double& yaw_deg, double& pitch_deg) {
  const Eigen::Vector3d forward = T.R.row(2).transpose();
  const double yaw = std::atan2(forward.y(), forward.x()) * 180.0 / std::numbers::pi;
  yaw_deg = yaw < 0 ? yaw + 360.0 : yaw;
  pitch_deg = std::asin(std::clamp(-forward.z(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

}  // namespace

IntersectionRecord read_intersection_record(const std::string& path) {
  const json j = read_json(path);
  check_version(j, path);
  // Required: the map file and per image the file, split, intrinsics and pose (what
  // localization and evaluation use). The rest is what the generator records about itself.
  IntersectionRecord r;
  r.name = field<std::string>(j, "name", path);
  r.style = optional_field<std::string>(j, "style", path, "");
  r.style_seen = optional_field<bool>(j, "style_seen", path, true);
  r.role = optional_field<std::string>(j, "role", path, "");
  r.seed = optional_field<std::uint64_t>(j, "seed", path, 0);
  const json m = field<json>(j, "map", path);
  r.map = field<std::string>(m, "file", path);
  r.map_points = optional_field<std::size_t>(m, "points", path, 0);
  r.crop_min = m.contains("crop_min") ? vec_from<Eigen::Vector3f>(m["crop_min"], path) : Eigen::Vector3f::Zero();
  r.crop_max = m.contains("crop_max") ? vec_from<Eigen::Vector3f>(m["crop_max"], path) : Eigen::Vector3f::Zero();
  r.voxel_size = optional_field<float>(m, "voxel_size", path, 0.f);
  r.lidar_rays = optional_field<std::size_t>(m, "lidar_rays", path, 0);
  r.lidar_returns = optional_field<std::size_t>(m, "lidar_returns", path, 0);
  r.lidar_drive_m = optional_field<double>(m, "drive_length_m", path, 0.0);
  std::map<std::string, int> per_split;  // images so far of each split, the default index
  for (const auto& im : array_field(j, "images", path)) {
    ImageRecord rec;
    std::string where = path + " image " + std::to_string(r.images.size());
    rec.image = field<std::string>(im, "image", where);
    where += " (" + rec.image + ")";
    rec.depth = optional_field<std::string>(im, "depth", where, "");
    rec.split = field<std::string>(im, "split", where);
    rec.index = optional_field<int>(im, "index", where, per_split[rec.split]++);
    rec.capture_group = optional_field<int>(im, "capture_group", where, rec.index);
    const json k = field<json>(im, "intrinsics", where);
    rec.K = {field<double>(k, "fx", where), field<double>(k, "fy", where), field<double>(k, "cx", where),
             field<double>(k, "cy", where), field<int>(k, "width", where), field<int>(k, "height", where)};
    TL_CHECK(rec.K.valid(), where << ": invalid intrinsics");
    rec.T_cam_world = pose_from(field<json>(im, "T_cam_world", where), where);
    if (im.contains("position")) {
      rec.position = vec_from<Eigen::Vector3d>(im["position"], where);
      check_position(rec.T_cam_world, rec.position, where);
    } else {
      rec.position = rec.T_cam_world.centre();
    }
    double yaw = 0, pitch = 0;
    yaw_pitch_of(rec.T_cam_world, yaw, pitch);
    rec.height = optional_field<double>(im, "height", where, rec.position.z());
    rec.yaw_deg = optional_field<double>(im, "yaw_deg", where, yaw);
    rec.pitch_deg = optional_field<double>(im, "pitch_deg", where, pitch);
    r.images.push_back(rec);
  }
  for (const auto& t : optional_array_field(j, "tiles", path)) {
    TileRecord tr;
    tr.index = field<int>(t, "index", path);
    tr.min_corner = vec_from<Eigen::Vector3f>(field<json>(t, "min_corner", path), path);
    tr.size = field<float>(t, "size", path);
    tr.points = field<std::size_t>(t, "points", path);
    tr.images = field<std::vector<int>>(t, "images", path);
    tr.fractions = field<std::vector<double>>(t, "fractions", path);
    TL_CHECK(tr.images.size() == tr.fractions.size(),
             path << ": tile " << tr.index << " images/fractions differ in length");
    for (int i : tr.images)
      TL_CHECK(i >= 0 && std::size_t(i) < r.images.size(), path << ": tile " << tr.index << " lists image " << i);
    r.tiles.push_back(tr);
  }
  return r;
}

}  // namespace trafficloc::io
