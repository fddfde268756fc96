#include "trafficloc/model/config.hpp"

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
  return j.dump();
}

ModelConfig model_config_from_json(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw Error(std::string("model config: malformed JSON (") + e.what() + ")");
  }
  ModelConfig c;
  try {
    c.preset = j.at("preset").get<std::string>();
    c.image_width = j.at("image_width").get<int>();
    c.image_height = j.at("image_height").get<int>();
    c.patch_stride = j.at("patch_stride").get<int>();
    c.backbone = j.at("backbone").get<std::string>();
    c.freeze_backbone = j.at("freeze_backbone").get<bool>();
    const auto ch = j.at("encoder_channels").get<std::vector<int>>();
    TL_CHECK(ch.size() == 4, "model config: encoder_channels needs 4 values");
    for (int i = 0; i < 4; ++i) c.encoder_channels[i] = ch[i];
    c.fine_stride = j.at("fine_stride").get<int>();
    c.fine_channels = j.at("fine_channels").get<int>();
    c.window = j.at("window").get<int>();
    c.points = j.at("points").get<int>();
    c.groups = j.at("groups").get<int>();
    c.knn = j.at("knn").get<int>();
    c.point_channels = j.at("point_channels").get<int>();
    c.local_layers = j.at("local_layers").get<int>();
    c.dim = j.at("dim").get<int>();
    c.heads = j.at("heads").get<int>();
    c.fusion_blocks = j.at("fusion_blocks").get<int>();
    c.mlp_ratio = j.at("mlp_ratio").get<int>();
    c.coarse_temperature = j.at("coarse_temperature").get<float>();
    c.fine_temperature = j.at("fine_temperature").get<float>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("model config: ") + e.what());
  }
  validate(c);
  return c;
}

}  // namespace trafficloc::model
