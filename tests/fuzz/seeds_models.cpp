// Seeds of the network-file targets: model files and checkpoints, TF.js graphs.
#include <cstring>

#include "seed_util.hpp"
#include "seeds.hpp"
#include "tiny_models.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/geometry/tile_groups.hpp"
#include "trafficloc/localize/map_file.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/model/trafficloc_net.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/nn/checkpoint.hpp"
#include "trafficloc/nn/model_file.hpp"

namespace trafficloc::fuzz {
namespace {

using namespace seed_util;

std::vector<Seed> model_seeds(const fs::path& work) {
  std::vector<Seed> s;
  cpu::CpuBackend be(1);
  const model::ModelConfig cfg = tiny_network_config();
  model::TrafficLocNet net(nn::Scope::root(be, 3), cfg);
  const fs::path f32 = work / "w32.tlm", f16 = work / "w16.tlm", ck = work / "ck.tlm", foreign = work / "foreign.tlm";
  model::save_model(net, f32.string(), false);
  model::save_model(net, f16.string(), true);
  const Bytes w32 = read_bytes(f32);
  s.push_back({"weights_f32.tlm", w32});
  s.push_back({"weights_f16.tlm", read_bytes(f16)});
  {
    TinyCheckpointModel m(nn::Scope::root(be, 4));
    nn::Adam adam(m.parameters(), nn::AdamOptions{});
    nn::save_checkpoint(ck.string(), m, adam, R"({"model":"tiny"})", R"({"step":0,"epoch":0})");
    s.push_back({"checkpoint.tlm", read_bytes(ck)});
  }
  {
    // Tensors of one network under the config of a wider one: readable, but it does not load.
    model::ModelConfig wide = cfg;
    wide.dim = 12;
    nn::write_model_file(foreign.string(), {"weights", model::to_json(wide), nn::snapshot(net), ""}, nn::Storage::f32);
    s.push_back({"broken_config.tlm", read_bytes(foreign), false});
    // Configs that ask for far more than the file holds: refused before anything is built.
    const auto huge = [&](const char* name, auto change) {
      model::ModelConfig c = cfg;
      change(c);
      nn::write_model_file(foreign.string(), {"weights", model::to_json(c), nn::snapshot(net), ""}, nn::Storage::f16);
      s.push_back({name, read_bytes(foreign), false});
    };
    huge("broken_config_dim_40000.tlm", [](model::ModelConfig& c) { c.dim = 40000; });
    huge("broken_config_dim_2048.tlm", [](model::ModelConfig& c) { c.dim = 2048; });
    huge("broken_config_blocks_100000.tlm", [](model::ModelConfig& c) { c.fusion_blocks = 100000; });
    huge("broken_config_input_1600x1024.tlm",
         [](model::ModelConfig& c) { c.image_width = 1600, c.image_height = 1024; });
  }
  {
    std::string text = model::to_json(cfg);
    const std::string from = "\"image_width\":64";
    if (text.find(from) == std::string::npos) throw std::runtime_error("seeds: config text");
    text.replace(text.find(from), from.size(), "\"image_width\":1e20");
    nn::write_model_file(foreign.string(), {"weights", text, nn::snapshot(net), ""}, nn::Storage::f32);
    s.push_back({"broken_config_range.tlm", read_bytes(foreign), false});
  }
  {
    // A prepared map of one tile (64 points, 8 groups, k 4), and one whose records lie.
    model::ModelConfig small = cfg;
    small.points = 64, small.groups = 8, small.knn = 4;
    PointCloud cloud;
    for (int i = 0; i < 64; ++i) cloud.xyz.emplace_back(float(i % 8), float(i / 8), float((i * 7) % 5));
    localize::PreparedMap map;
    map.ground = GroundHeight(cloud);
    Tile tile;
    tile.size = 8;
    const TileNormalisation n = tile_normalisation(tile, NormalisedRange::minus_one_to_one);
    model::TileInput in;
    for (const Eigen::Vector3f& p : cloud.xyz) in.points.push_back(n.to_normalised(p));
    in.groups = make_tile_groups(in.points, 8, 4, 1);
    map.tiles.push_back(tile);
    map.normalisations.push_back(n);
    map.inputs.push_back(in);
    const fs::path site = work / "site.tlmap";
    localize::write_prepared_map(site.string(), map, small, {}, "map.pcd");
    s.push_back({"prepared_map.tlmap", read_bytes(site)});
    map.inputs[0].groups.centre_knn[5] = 99;
    localize::write_prepared_map(site.string(), map, small, {}, "map.pcd");
    s.push_back({"broken_prepared_map_index.tlmap", read_bytes(site), false});
  }
  Bytes magic = w32;
  magic[0] = 'X';
  s.push_back({"broken_magic.tlm", magic, false});
  Bytes version = w32;
  version[8] = 2;
  s.push_back({"broken_version.tlm", version, false});
  s.push_back({"broken_truncated.tlm", truncated(w32, 100), false});
  return s;
}

void put_u16(Bytes& b, unsigned v) { b.push_back(std::uint8_t(v)), b.push_back(std::uint8_t(v >> 8)); }
void put_f32(Bytes& b, float f) {
  std::uint8_t q[4];
  std::memcpy(q, &f, 4);
  b.insert(b.end(), q, q + 4);
}

// A small TF.js graph in the layout of the CenterNet model: the input, the stem convolution
// with its fused bias and hard-swish, and weights in each stored dtype (float32, float16,
// uint8 / uint16 affine quantization, int32).
std::vector<Seed> tfjs_seeds() {
  const std::string json = R"({"format":"graph-model","generatedBy":"trafficloc seeds","convertedBy":"hand",
"modelTopology":{"node":[
 {"name":"tower_0/images","op":"Placeholder","attr":{"dtype":{"type":"DT_FLOAT"}}},
 {"name":"three","op":"Const","attr":{"dtype":{"type":"DT_FLOAT"}}},
 {"name":"sixth","op":"Const","attr":{"dtype":{"type":"DT_FLOAT"}}},
 {"name":"tower_0/MobilenetV3/Conv/Conv2D","op":"_FusedConv2D","input":["tower_0/images","conv_w","conv_b"],
  "attr":{"padding":{"s":"U0FNRQ=="},"strides":{"list":{"i":["1","2","2","1"]}},"data_format":{"s":"TkhXQw=="},
          "dilations":{"list":{"i":["1","1","1","1"]}},"fused_ops":{"list":{"s":["Qmlhc0FkZA=="]}},
          "num_args":{"i":"1"},"epsilon":{"f":0},"use_cudnn_on_gpu":{"b":true}}},
 {"name":"tower_0/MobilenetV3/Conv/hard_swish/add","op":"AddV2","input":["tower_0/MobilenetV3/Conv/Conv2D","three"]},
 {"name":"tower_0/MobilenetV3/Conv/hard_swish/mul","op":"Mul","input":["tower_0/MobilenetV3/Conv/Conv2D","sixth"]},
 {"name":"tower_0/MobilenetV3/Conv/hard_swish/mul_1","op":"Mul","input":["tower_0/MobilenetV3/Conv/hard_swish/mul","tower_0/MobilenetV3/Conv/hard_swish/add"]}
]},
"weightsManifest":[{"paths":["w.bin"],"weights":[
 {"name":"conv_w","shape":[3,3,3,4],"dtype":"float32"},
 {"name":"conv_b","shape":[4],"dtype":"float32","quantization":{"dtype":"float16"}},
 {"name":"three","shape":[],"dtype":"float32"},
 {"name":"sixth","shape":[],"dtype":"float32"},
 {"name":"q8","shape":[2,2],"dtype":"float32","quantization":{"dtype":"uint8","scale":0.5,"min":-1}},
 {"name":"q16","shape":["3"],"dtype":"float32","quantization":{"dtype":"uint16","scale":0.25,"min":0}},
 {"name":"idx","shape":[2],"dtype":"int32"}]}]})";
  Bytes w;
  for (int i = 0; i < 3 * 3 * 3 * 4; ++i) put_f32(w, 0.01f * float(i % 17) - 0.05f);
  for (unsigned h : {0x3c00u, 0xbc00u, 0x3800u, 0x0001u}) put_u16(w, h);  // 1, -1, 0.5, the smallest denormal
  put_f32(w, 3.f);
  put_f32(w, 1.f / 6.f);
  for (int i = 0; i < 4; ++i) w.push_back(std::uint8_t(i * 60));
  for (unsigned v : {0u, 1000u, 65535u}) put_u16(w, v);
  for (std::int32_t v : {7, -3}) {
    std::uint8_t q[4];
    std::memcpy(q, &v, 4);
    w.insert(w.end(), q, q + 4);
  }
  const auto join = [](const std::string& j, const Bytes& bin) {
    Bytes b = text_bytes(j);
    b.push_back(0);
    b.insert(b.end(), bin.begin(), bin.end());
    return b;
  };
  std::vector<Seed> s;
  s.push_back({"stem.tfjs", join(json, w)});
  s.push_back({"broken_short_weights.tfjs", join(json, truncated(w, 3)), false});
  s.push_back({"broken_long_weights.tfjs", join(json, [&] { Bytes l = w; l.push_back(0); return l; }()), false});
  s.push_back({"broken_no_weights.tfjs", text_bytes(json), false});
  s.push_back({"broken_missing_file.tfjs", join(bytes_text(replaced(text_bytes(json), "\"w.bin\"", "\"x.bin\"")), w), false});
  // A manifest path naming the model's own folder (found by the fuzzer: reading a folder threw
  // past the parser's error handling).
  // An int32 weight with no elements (found by the fuzzer: memcpy from a null data()), the
  // weight file without its 8 bytes.
  s.push_back({"empty_int32_weight.tfjs",
               join(bytes_text(replaced(text_bytes(json), "\"shape\":[2],\"dtype\":\"int32\"", "\"shape\":[0],\"dtype\":\"int32\"")),
                    truncated(w, 8)),
               true});
  s.push_back({"broken_path_is_a_folder.tfjs", join(bytes_text(replaced(text_bytes(json), "\"w.bin\"", "\"\"")), w), false});
  // 2^62 x 4 elements: 2^64, zero in 64 bits.
  s.push_back({"broken_huge_shape.tfjs",
               join(bytes_text(replaced(text_bytes(json), "[3,3,3,4]", "[\"4611686018427387904\",4,1,1]")), w), false});
  s.push_back({"broken_nan.tfjs", join(json, [&] { Bytes n = w; n[3] = 0x7f, n[2] = 0xc0; return n; }()), false});
  return s;
}

}  // namespace

std::vector<Seed> make_model_seeds(const std::string& target, const std::string& work_dir) {
  const fs::path work = fs::path(work_dir) / ("seeds-" + target);
  fs::create_directories(work);
  std::vector<Seed> s;
  if (target == "model_file") s = model_seeds(work);
  else if (target == "tfjs") s = tfjs_seeds();
  else throw std::invalid_argument("unknown fuzz target '" + target + "'");
  fs::remove_all(work);
  return s;
}

}  // namespace trafficloc::fuzz
