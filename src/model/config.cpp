#include "trafficloc/model/config.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>

#include "trafficloc/core/error.hpp"

namespace trafficloc::model {

ModelConfig model_preset(const std::string& name) {
  ModelConfig c;
  if (name == "edge") return c;
  TL_CHECK(name == "paper", "unknown model preset '" << name << "' (edge or paper)");
  c.preset = "paper";
  c.backbone = "scratch";  // the pretrained backbone's fine map is at 1/4, the paper's at 1/2
  const int channels[4] = {64, 128, 256, 256};
  for (int i = 0; i < 4; ++i) c.encoder_channels[i] = channels[i];
  c.fine_stride = 2;
  c.fine_channels = 64;
  c.points = 20480;
  c.groups = 512;
  c.point_channels = 128;
  c.local_layers = 3;
  c.dim = 256;
  c.fusion_blocks = 4;
  return c;
}

void validate(const ModelConfig& c) {
  auto positive = [](int v, const char* what) { TL_CHECK(v > 0, "model config: " << what << " must be positive, got " << v); };
  positive(c.image_width, "image_width");
  positive(c.image_height, "image_height");
  TL_CHECK(c.patch_stride == 16, "model config: patch_stride must be 16 (the encoder's coarsest map)");
  TL_CHECK(c.image_width % 16 == 0 && c.image_height % 16 == 0,
           "model config: the input size " << c.image_width << "x" << c.image_height << " must be a multiple of 16");
  TL_CHECK(c.fine_stride == 2 || c.fine_stride == 4, "model config: fine_stride must be 2 or 4");
  for (int v : c.encoder_channels) positive(v, "encoder_channels");
  positive(c.fine_channels, "fine_channels");
  TL_CHECK(c.window >= 2 && c.window % 2 == 0, "model config: window must be even and >= 2");
  positive(c.points, "points");
  TL_CHECK(c.groups > 0 && c.groups <= c.points, "model config: groups must be in [1, points]");
  TL_CHECK(c.knn > 0 && c.knn <= c.groups, "model config: knn must be in [1, groups]");
  positive(c.point_channels, "point_channels");
  TL_CHECK(c.local_layers >= 0, "model config: local_layers must be >= 0");
  positive(c.dim, "dim");
  TL_CHECK(c.heads > 0 && c.dim % c.heads == 0, "model config: dim " << c.dim << " does not split into " << c.heads << " heads");
  TL_CHECK(c.dim % 4 == 0, "model config: dim must be a multiple of 4 (sinusoidal encodings)");
  positive(c.fusion_blocks, "fusion_blocks");
  positive(c.mlp_ratio, "mlp_ratio");
  TL_CHECK(c.coarse_temperature > 0 && c.fine_temperature > 0, "model config: temperatures must be positive");
  TL_CHECK(c.backbone == "scratch" || c.backbone == "mobilenet",
           "model config: unknown backbone '" << c.backbone << "' (mobilenet or scratch)");
  TL_CHECK(c.backbone == "scratch" || c.fine_stride == 4, "model config: the mobilenet backbone needs fine_stride 4");
  // Upper bounds far above both presets: a config (from a file, say) cannot ask for activations of
  // gigabytes. Weights are bounded separately by the file's own tensors (load_model).
  auto at_most = [](int v, int limit, const char* what) {
    TL_CHECK(v <= limit, "model config: " << what << " " << v << " exceeds the limit " << limit);
  };
  at_most(c.image_width, 2048, "image_width");
  at_most(c.image_height, 2048, "image_height");
  TL_CHECK(std::int64_t(c.image_width) * c.image_height <= 1024 * 1024,
           "model config: the input " << c.image_width << "x" << c.image_height
                                      << " exceeds the limit of 1024 x 1024 pixels");
  for (int v : c.encoder_channels) at_most(v, 2048, "encoder_channels");
  at_most(c.fine_channels, 512, "fine_channels");
  at_most(c.window, 64, "window");
  at_most(c.points, 131072, "points");
  at_most(c.groups, 4096, "groups");
  at_most(c.knn, 64, "knn");
  at_most(c.point_channels, 512, "point_channels");
  at_most(c.local_layers, 16, "local_layers");
  at_most(c.dim, 2048, "dim");
  at_most(c.heads, 16, "heads");
  at_most(c.fusion_blocks, 64, "fusion_blocks");
  at_most(c.mlp_ratio, 8, "mlp_ratio");
  TL_CHECK(c.token_blocks >= 0 && c.fine_blocks >= 0, "model config: token_blocks and fine_blocks must be >= 0");
  at_most(c.token_blocks, 8, "token_blocks");
  at_most(c.fine_blocks, 8, "fine_blocks");
}

std::string to_json(const ModelConfig& c) {
  nlohmann::json j = {
      {"preset", c.preset}, {"image_width", c.image_width}, {"image_height", c.image_height},
      {"patch_stride", c.patch_stride}, {"backbone", c.backbone}, {"freeze_backbone", c.freeze_backbone},
      {"encoder_channels", {c.encoder_channels[0], c.encoder_channels[1], c.encoder_channels[2], c.encoder_channels[3]}},
      {"fine_stride", c.fine_stride}, {"fine_channels", c.fine_channels}, {"window", c.window},
      {"points", c.points}, {"groups", c.groups}, {"knn", c.knn},
      {"point_channels", c.point_channels}, {"local_layers", c.local_layers}, {"dim", c.dim},
      {"heads", c.heads}, {"fusion_blocks", c.fusion_blocks}, {"mlp_ratio", c.mlp_ratio},
      {"coarse_temperature", c.coarse_temperature}, {"fine_temperature", c.fine_temperature}};
  // Only when on: older configs stay byte-identical.
  if (c.fine_context) j["fine_context"] = true;
  if (c.token_blocks > 0) j["token_blocks"] = c.token_blocks;
  if (c.fine_blocks > 0) j["fine_blocks"] = c.fine_blocks;
  return j.dump();
}

ModelConfig model_config_from_json(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw Error(std::string("model config: malformed JSON (") + e.what() + ")");
  }
  // Numbers by hand: nlohmann's get<int>() of 1e20 or get<float>() of 1e300 is undefined behaviour.
  const auto integer = [&](const char* key) -> int {
    const nlohmann::json& v = j.at(key);
    constexpr std::int64_t lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
    const bool ok = v.is_number_unsigned() ? v.get<std::uint64_t>() <= std::uint64_t(hi)
                                           : v.is_number_integer() && v.get<std::int64_t>() >= lo && v.get<std::int64_t>() <= hi;
    TL_CHECK(ok, "model config: '" << key << "' is not an integer in range: " << v.dump());
    return v.get<int>();
  };
  const auto number = [&](const char* key) -> float {
    const nlohmann::json& v = j.at(key);
    TL_CHECK(v.is_number() && std::abs(v.get<double>()) <= std::numeric_limits<float>::max(),
             "model config: '" << key << "' is not a number in range: " << v.dump());
    return v.get<float>();
  };
  ModelConfig c;
  try {
    TL_CHECK(j.is_object(), "model config: not a JSON object");
    c.preset = j.at("preset").get<std::string>();
    c.image_width = integer("image_width");
    c.image_height = integer("image_height");
    c.patch_stride = integer("patch_stride");
    c.backbone = j.at("backbone").get<std::string>();
    c.freeze_backbone = j.at("freeze_backbone").get<bool>();
    const nlohmann::json& ch = j.at("encoder_channels");
    TL_CHECK(ch.is_array() && ch.size() == 4, "model config: encoder_channels needs 4 values");
    for (int i = 0; i < 4; ++i) {
      TL_CHECK(ch[i].is_number_unsigned() && ch[i].get<std::uint64_t>() <= std::uint64_t(std::numeric_limits<int>::max()),
               "model config: encoder_channels holds " << ch[i].dump());
      c.encoder_channels[i] = ch[i].get<int>();
    }
    c.fine_stride = integer("fine_stride");
    c.fine_channels = integer("fine_channels");
    c.window = integer("window");
    c.points = integer("points");
    c.groups = integer("groups");
    c.knn = integer("knn");
    c.point_channels = integer("point_channels");
    c.local_layers = integer("local_layers");
    c.dim = integer("dim");
    c.heads = integer("heads");
    c.fusion_blocks = integer("fusion_blocks");
    c.mlp_ratio = integer("mlp_ratio");
    c.coarse_temperature = number("coarse_temperature");
    c.fine_temperature = number("fine_temperature");
    if (j.contains("fine_context")) {
      TL_CHECK(j.at("fine_context").is_boolean(), "model config: 'fine_context' is not true or false");
      c.fine_context = j.at("fine_context").get<bool>();
    }
    if (j.contains("token_blocks")) c.token_blocks = integer("token_blocks");
    if (j.contains("fine_blocks")) c.fine_blocks = integer("fine_blocks");
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("model config: ") + e.what());
  }
  validate(c);
  return c;
}

}  // namespace trafficloc::model
