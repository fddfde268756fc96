#include "trafficloc/localize/map_file.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "trafficloc/core/error.hpp"
#include "trafficloc/nn/model_file.hpp"

namespace trafficloc::localize {

namespace {

using nlohmann::json;

// Indices are stored as fp32 values, exact below 2^24 (a tile has at most a few thousand).
constexpr std::uint32_t kMaxIndex = 1u << 24;

template <class Index>
std::vector<float> as_floats(const std::vector<Index>& v) {
  std::vector<float> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    TL_CHECK(v[i] < kMaxIndex, "prepared map: index " << v[i] << " is too large to store");
    out[i] = float(v[i]);
  }
  return out;
}

nn::TensorRecord record(std::string name, tensor::Shape shape, std::vector<float> values) {
  return nn::TensorRecord{std::move(name), std::move(shape), std::move(values)};
}

class Reader {
 public:
  Reader(const std::string& path, const nn::ModelFileContents& file) : path_(path) {
    for (const nn::TensorRecord& r : file.tensors) by_name_[r.name] = &r;
  }

  // The record of that name with `rows` rows (-1: any) and `cols` columns (0: a 1-D record).
  const nn::TensorRecord& get(const std::string& name, int64_t rows, int64_t cols) const {
    const nn::TensorRecord& r = find(name);
    const bool ok = cols == 0 ? r.shape.size() == 1 && (rows < 0 || r.shape[0] == rows)
                              : r.shape.size() == 2 && (rows < 0 || r.shape[0] == rows) && r.shape[1] == cols;
    TL_CHECK(ok, where() << "record '" << name << "' has shape " << nn::shape_text(r.shape));
    for (float v : r.values) TL_CHECK(std::isfinite(v), where() << "record '" << name << "' holds a non-finite value");
    return r;
  }

  // A 2-D grid of heights: NaN marks an empty cell, infinities are refused (by GroundHeight).
  const nn::TensorRecord& grid(const std::string& name) const {
    const nn::TensorRecord& r = find(name);
    TL_CHECK(r.shape.size() == 2, where() << "record '" << name << "' has shape " << nn::shape_text(r.shape));
    return r;
  }

  // Integral values in [0, bound).
  std::vector<std::uint32_t> indices(const std::string& name, int64_t rows, int64_t cols, std::size_t bound) const {
    const nn::TensorRecord& r = get(name, rows, cols);
    std::vector<std::uint32_t> out(r.values.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      const float v = r.values[i];
      TL_CHECK(v >= 0 && v == std::floor(v) && double(v) < double(bound),
               where() << "record '" << name << "' has index " << v << " outside [0, " << bound << ")");
      out[i] = std::uint32_t(v);
    }
    return out;
  }

  std::string where() const { return "prepared map '" + path_ + "': "; }

 private:
  const nn::TensorRecord& find(const std::string& name) const {
    auto it = by_name_.find(name);
    TL_CHECK(it != by_name_.end(), where() << "no record '" << name << "'");
    return *it->second;
  }
  std::string path_;
  std::map<std::string, const nn::TensorRecord*> by_name_;
};

int json_int(const json& j, const char* key, const std::string& where) {
  TL_CHECK(j.contains(key) && j[key].is_number_integer(), where << "the header has no integer '" << key << "'");
  return j[key].get<int>();
}

}  // namespace

void write_prepared_map(const std::string& path, const PreparedMap& map, const model::ModelConfig& config,
                        const MapOptions& options, const std::string& source) {
  TL_CHECK(map.tiles.size() == map.inputs.size() && map.tiles.size() == map.normalisations.size(),
           "prepared map: tiles, inputs and normalisations differ in number");
  json header = {{"points", config.points},
                 {"groups", config.groups},
                 {"knn", config.knn},
                 {"tile_size", options.tiling.size},
                 {"tile_stride", options.tiling.stride},
                 {"min_points", options.tiling.min_points},
                 {"seed", options.seed},
                 {"prior", options.prior ? json{options.prior->x(), options.prior->y()} : json(nullptr)},
                 {"prior_radius", options.prior_radius},
                 {"source", source},
                 {"ground_cell", map.ground.cell()},
                 {"ground_origin", {map.ground.origin().x(), map.ground.origin().y()}}};
  nn::ModelFileContents file;
  file.kind = kPreparedMapKind;
  file.config_json = header.dump();
  std::vector<float> tiles;
  for (std::size_t i = 0; i < map.tiles.size(); ++i) {
    const Tile& t = map.tiles[i];
    const TileNormalisation& n = map.normalisations[i];
    tiles.insert(tiles.end(), {t.min_corner.x(), t.min_corner.y(), t.min_corner.z(), t.size, n.offset.x(),
                               n.offset.y(), n.offset.z(), n.scale});
  }
  file.tensors.push_back(record("tiles", {int64_t(map.tiles.size()), 8}, std::move(tiles)));
  for (std::size_t i = 0; i < map.inputs.size(); ++i) {
    const model::TileInput& in = map.inputs[i];
    const std::string prefix = "tiles." + std::to_string(i) + ".";
    std::vector<float> xyz;
    for (const Eigen::Vector3f& p : in.points) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
    const int64_t n = int64_t(in.points.size()), m = int64_t(in.groups.centre_indices.size());
    file.tensors.push_back(record(prefix + "points", {n, 3}, std::move(xyz)));
    file.tensors.push_back(record(prefix + "centre_indices", {m}, as_floats(in.groups.centre_indices)));
    file.tensors.push_back(record(prefix + "group_of_point", {n}, as_floats(in.groups.groups.group_of_point)));
    file.tensors.push_back(record(prefix + "centre_knn", {m, int64_t(in.groups.k)}, as_floats(in.groups.centre_knn)));
  }
  file.tensors.push_back(
      record("ground", {int64_t(map.ground.rows()), int64_t(map.ground.cols())}, map.ground.values()));
  // Points and heights stay fp32: fp16 would move a point of a 50 m tile by up to 2.5 cm.
  nn::write_model_file(path, file, nn::Storage::f32);
}

PreparedMap read_prepared_map(const std::string& path, const model::ModelConfig& config, PreparedMapInfo* info) {
  const nn::ModelFileContents file = nn::read_model_file(path);
  const Reader r(path, file);
  TL_CHECK(file.kind == kPreparedMapKind, r.where() << "the file holds '" << file.kind
                                                    << "', not a prepared map (make one with `trafficloc map prepare`)");
  json h;
  try {
    h = json::parse(file.config_json);
  } catch (const json::exception&) {
    TL_CHECK(false, r.where() << "the header is not JSON");
  }
  TL_CHECK(h.is_object(), r.where() << "the header is not an object");
  PreparedMapInfo meta;
  meta.points = json_int(h, "points", r.where());
  meta.groups = json_int(h, "groups", r.where());
  meta.knn = json_int(h, "knn", r.where());
  TL_CHECK(meta.points == config.points && meta.groups == config.groups && meta.knn == config.knn,
           r.where() << "prepared for tiles of " << meta.points << " points, " << meta.groups << " groups, k "
                     << meta.knn << "; this model takes " << config.points << ", " << config.groups << ", k "
                     << config.knn << " (prepare it again with this model)");
  try {
    meta.options.tiling.size = h.at("tile_size").get<float>();
    meta.options.tiling.stride = h.at("tile_stride").get<float>();
    meta.options.tiling.min_points = h.at("min_points").get<std::size_t>();
    meta.options.seed = h.at("seed").get<std::uint64_t>();
    meta.options.prior_radius = h.at("prior_radius").get<double>();
    if (!h.at("prior").is_null())
      meta.options.prior = Eigen::Vector2d(h["prior"].at(0).get<double>(), h["prior"].at(1).get<double>());
    meta.source = h.at("source").get<std::string>();
  } catch (const json::exception& e) {
    TL_CHECK(false, r.where() << "a malformed header field (" << e.what() << ")");
  }

  PreparedMap map;
  const nn::TensorRecord& tiles = r.get("tiles", -1, 8);
  const std::size_t count = std::size_t(tiles.shape[0]);
  TL_CHECK(count > 0, r.where() << "no tiles");
  TL_CHECK(file.tensors.size() == 2 + 4 * count, r.where() << file.tensors.size() << " records for " << count << " tiles");
  const std::size_t N = std::size_t(config.points), M = std::size_t(config.groups), k = std::size_t(config.knn);
  for (std::size_t i = 0; i < count; ++i) {
    const float* t = tiles.values.data() + 8 * i;
    Tile tile;
    tile.min_corner = Eigen::Vector3f(t[0], t[1], t[2]);
    tile.size = t[3];
    TileNormalisation n;
    n.offset = Eigen::Vector3f(t[4], t[5], t[6]);
    n.scale = t[7];
    TL_CHECK(tile.size > 0 && n.scale > 0, r.where() << "tile " << i << " has a non-positive size or scale");

    const std::string prefix = "tiles." + std::to_string(i) + ".";
    model::TileInput in;
    const nn::TensorRecord& xyz = r.get(prefix + "points", int64_t(N), 3);
    in.points.resize(N);
    for (std::size_t p = 0; p < N; ++p) in.points[p] = Eigen::Vector3f(xyz.values[3 * p], xyz.values[3 * p + 1], xyz.values[3 * p + 2]);
    TileGroups& g = in.groups;
    g.k = k;
    g.centre_indices = r.indices(prefix + "centre_indices", int64_t(M), 0, N);
    g.groups.group_of_point = r.indices(prefix + "group_of_point", int64_t(N), 0, M);
    g.centre_knn = r.indices(prefix + "centre_knn", int64_t(M), int64_t(k), M);
    for (std::uint32_t c : g.centre_indices) g.centres.push_back(in.points[c]);
    g.groups.members.assign(M, {});
    for (std::size_t p = 0; p < N; ++p) g.groups.members[g.groups.group_of_point[p]].push_back(std::uint32_t(p));
    for (std::size_t c = 0; c < M; ++c)
      TL_CHECK(g.groups.group_of_point[g.centre_indices[c]] == c && g.centre_knn[c * k] == c,
               r.where() << "tile " << i << ": group " << c << " does not hold its own centre");
    map.tiles.push_back(std::move(tile));
    map.normalisations.push_back(n);
    map.inputs.push_back(std::move(in));
  }
  const nn::TensorRecord& ground = r.grid("ground");
  try {
    const Eigen::Vector2d origin(h.at("ground_origin").at(0).get<double>(), h.at("ground_origin").at(1).get<double>());
    map.ground = GroundHeight(h.at("ground_cell").get<double>(), origin, int(ground.shape[1]), int(ground.shape[0]),
                              ground.values);
  } catch (const json::exception& e) {
    TL_CHECK(false, r.where() << "a malformed ground field (" << e.what() << ")");
  } catch (const Error& e) {
    TL_CHECK(false, r.where() << e.what());
  }
  meta.tiles = count;
  if (info) *info = meta;
  return map;
}

PreparedMap tiles_near(PreparedMap map, const Eigen::Vector2d& prior, double radius) {
  PreparedMap out;
  out.ground = std::move(map.ground);
  for (std::size_t i = 0; i < map.tiles.size(); ++i) {
    const Eigen::Vector3f c = map.tiles[i].centre();
    if ((Eigen::Vector2d(c.x(), c.y()) - prior).norm() > radius) continue;
    out.tiles.push_back(std::move(map.tiles[i]));
    out.inputs.push_back(std::move(map.inputs[i]));
    out.normalisations.push_back(map.normalisations[i]);
  }
  TL_CHECK(!out.tiles.empty(), "the prepared map has no tile within " << radius << " m of the prior (" << prior.x()
                                                                      << ", " << prior.y() << ")");
  return out;
}

PointCloud prepared_points(const PreparedMap& map) {
  PointCloud cloud;
  for (std::size_t i = 0; i < map.inputs.size(); ++i)
    for (const Eigen::Vector3f& q : map.inputs[i].points) cloud.xyz.push_back(map.normalisations[i].to_world(q));
  return cloud;
}

bool looks_like_prepared_map(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char magic[8] = {};
  return f.read(magic, 8) && std::memcmp(magic, "TLMODEL", 8) == 0;
}

}  // namespace trafficloc::localize
