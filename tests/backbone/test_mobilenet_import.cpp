// The imported CenterNet MobileNetV3 against TF.js itself: centernet_reference.bin holds the
// feature maps that @tensorflow/tfjs 4.22.0 computed for one fixed image (make_reference.mjs).
// Both backends must agree with it to |ours - tfjs| <= 1e-3 * max |tfjs| per feature map.
#include <gtest/gtest.h>

#include <algorithm>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <random>

#include "trafficloc/backbone/mobilenet_backbone.hpp"
#include "trafficloc/backbone/tfjs_graph.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::backbone {
namespace {

namespace fs = std::filesystem;
using tensor::Shape;
using tensor::Tensor;

constexpr double kTolerance = 1e-3;  // max abs error relative to the reference's max abs

const fs::path kSource = TRAFFICLOC_SOURCE_DIR;
const fs::path kModel = kSource / "models" / "centernet";
const fs::path kReference = kSource / "tests" / "backbone";

std::vector<char> read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  EXPECT_TRUE(f) << p;
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

struct RefTensor {
  std::string name;
  Shape shape;  // NHWC
  std::vector<float> values;
};

struct Reference {
  Shape image_shape;  // NHWC
  std::vector<float> image;  // NCHW, 0-255
  std::vector<RefTensor> outputs;
};

const Reference& reference() {
  static const Reference r = [] {
    Reference ref;
    const std::vector<char> meta = read_bytes(kReference / "centernet_reference.json");
    const std::vector<char> bin = read_bytes(kReference / "centernet_reference.bin");
    const nlohmann::json j = nlohmann::json::parse(meta.begin(), meta.end());
    for (const auto& t : j.at("tensors")) {
      const Shape s = t.at("shape").get<Shape>();
      const std::size_t off = t.at("offset").get<std::size_t>(), n = std::size_t(tensor::numel_of(s));
      if (t.at("dtype") == "uint8") {
        ref.image_shape = s;
        const int64_t H = s[1], W = s[2];
        ref.image.resize(n);
        for (int64_t c = 0; c < 3; ++c)
          for (int64_t y = 0; y < H; ++y)
            for (int64_t x = 0; x < W; ++x)
              ref.image[std::size_t((c * H + y) * W + x)] = float(uint8_t(bin.at(off + std::size_t((y * W + x) * 3 + c))));
      } else {
        RefTensor rt{t.at("name").get<std::string>(), s, std::vector<float>(n)};
        std::memcpy(rt.values.data(), bin.data() + off, n * 4);
        ref.outputs.push_back(std::move(rt));
      }
    }
    return ref;
  }();
  return r;
}

const Tensor& feature(const BackboneFeatures& f, const std::string& name) {
  if (name == "stride4") return f.stride4;
  if (name == "stride8") return f.stride8;
  if (name == "stride16") return f.stride16;
  if (name == "stride32") return f.stride32;
  throw Error("no feature " + name);
}

// max |ours - ref| / max |ref| over one NCHW feature map against its NHWC reference.
double relative_error(const Tensor& ours, const RefTensor& ref) {
  const Shape& s = ref.shape;
  EXPECT_EQ(ours.shape(), (Shape{s[0], s[3], s[1], s[2]})) << ref.name;
  if (ours.shape() != Shape{s[0], s[3], s[1], s[2]}) return 1e9;
  const std::vector<float> v = ours.to_host();
  double err = 0, mag = 0;
  const int64_t H = s[1], W = s[2], C = s[3];
  for (int64_t y = 0; y < H; ++y)
    for (int64_t x = 0; x < W; ++x)
      for (int64_t c = 0; c < C; ++c) {
        const double r = ref.values[std::size_t((y * W + x) * C + c)];
        const double o = v[std::size_t((c * H + y) * W + x)];
        if (!std::isfinite(o)) return 1e9;
        err = std::max(err, std::abs(o - r));
        mag = std::max(mag, std::abs(r));
      }
  return err / std::max(mag, 1e-12);
}

void check_against_tfjs(Backend& be, const char* label) {
  const Reference& ref = reference();
  MobileNetV3Backbone net(nn::Scope::root(be, 0), kModel.string());
  tensor::NoGradGuard ng;
  const Shape& is = ref.image_shape;
  Tensor image = Tensor::from_host(be, {1, 3, is[1], is[2]}, std::span<const float>(ref.image));
  const BackboneFeatures f = net.forward(image);
  ASSERT_EQ(ref.outputs.size(), 4u);
  for (const RefTensor& r : ref.outputs) {
    const double e = relative_error(feature(f, r.name), r);
    std::printf("[ %s ] %-8s max|err|/max|ref| = %.2e\n", label, r.name.c_str(), e);
    EXPECT_LT(e, kTolerance) << label << " " << r.name;
  }
}

TEST(MobileNetImport, CpuMatchesTfjs) {
  cpu::CpuBackend be(2);
  check_against_tfjs(be, "cpu");
}

TEST(MobileNetImport, VulkanMatchesTfjs) {
  vk::VulkanBackend be;
  check_against_tfjs(be, "vulkan");
}

TEST(MobileNetImport, ArchitectureAndParameters) {
  cpu::CpuBackend be(1);
  MobileNetV3Backbone net(nn::Scope::root(be, 0), kModel.string());
  EXPECT_EQ(net.channels4, 128);
  EXPECT_EQ(net.channels8, 32);
  EXPECT_EQ(net.channels16, 88);
  EXPECT_EQ(net.channels32, 480);
  EXPECT_EQ(net.blocks.size(), 15u);
  std::vector<std::string> names;
  for (const auto& p : net.named_parameters()) names.push_back(p.name);
  for (const char* want : {"stem.weight", "stem.bias", "blocks.0.depthwise.weight", "blocks.3.expand.weight",
                           "blocks.3.se.reduce.weight", "blocks.14.project.bias", "last.weight",
                           "head.lateral4.conv.depthwise.weight", "head.up32.y.pointwise.bias", "head.se.expand.weight"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  EXPECT_EQ(net.named_parameters().size(), names.size());
  // Shapes in this library's layout: conv OIHW, depthwise C1HW.
  for (const auto& p : net.named_parameters()) {
    if (p.name == "stem.weight") { EXPECT_EQ(p.tensor->shape(), (Shape{16, 3, 3, 3})); }
    if (p.name == "blocks.3.depthwise.weight") { EXPECT_EQ(p.tensor->shape(), (Shape{72, 1, 5, 5})); }
  }
  // Every float kernel and bias of the trunk and the head's top-down path, and nothing else:
  // the graph's other floats are the class / size heads and hard-swish constants.
  const TfjsGraph g = TfjsGraph::load((kModel / "centernet.json").string());
  int64_t head_only = 0;
  for (const char* n : {"CenternetHead/centernet_cls_output/depthwise_weights", "CenternetHead/centernet_cls_output/pointwise_weights",
                        "CenternetHead/centernet_cls_output/biases", "CenternetHead/centernet_wh_output/depthwise_weights",
                        "CenternetHead/centernet_wh_output/pointwise_weights", "CenternetHead/centernet_wh_output/biases"})
    head_only += g.weight(n).numel();
  EXPECT_EQ(g.weight_values(), 2015065);  // as the manifest lists
  std::printf("parameters: %zu tensors, %lld values\n", names.size(), (long long)net.parameter_count());
  EXPECT_GT(net.parameter_count(), 1500000);
  EXPECT_LT(net.parameter_count() + head_only, g.weight_values());
  // Ordinary parameters: gradients reach the stem, and freezing stops them.
  EXPECT_EQ(net.parameters().size(), names.size());
  std::vector<float> img(3 * 64 * 64);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 255.f);
  for (float& v : img) v = u(rng);
  Tensor x = Tensor::from_host(be, {1, 3, 64, 64}, std::span<const float>(img));
  const BackboneFeatures f = net.forward(x);
  tensor::backward({{f.stride4, Tensor()}, {f.stride32, Tensor()}});
  EXPECT_TRUE(net.stem->weight.grad().defined());
  const std::vector<float> gs = net.stem->weight.grad().to_host();
  EXPECT_GT(*std::max_element(gs.begin(), gs.end(), [](float a, float b) { return std::abs(a) < std::abs(b); }), 0.f);
  net.set_frozen(true);
  EXPECT_TRUE(net.parameters().empty());
  EXPECT_THROW(net.forward(Tensor::zeros(be, {1, 3, 48, 64})), Error);
}

// Copies the model to a temp dir, damages it, and expects one-line Errors.
class DamagedModel : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("trafficloc_centernet_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    for (const char* f : {"centernet.json", "centernet.bin"})
      fs::copy_file(kModel / f, dir / f, fs::copy_options::overwrite_existing);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string load_error() {
    cpu::CpuBackend be(1);
    try {
      MobileNetV3Backbone net(nn::Scope::root(be, 0), dir.string());
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  void rewrite(const char* name, const std::function<void(std::vector<char>&)>& damage) {
    std::vector<char> bytes = read_bytes(dir / name);
    damage(bytes);
    std::ofstream(dir / name, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
  }
  static void expect_one_line(const std::string& msg, const char* contains) {
    std::printf("  error: %s\n", msg.c_str());
    EXPECT_NE(msg.find(contains), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  fs::path dir;
};

TEST_F(DamagedModel, TruncatedWeights) {
  rewrite("centernet.bin", [](std::vector<char>& b) { b.resize(b.size() - 1000); });
  expect_one_line(load_error(), "truncated");
}

TEST_F(DamagedModel, OverwrittenWeights) {
  rewrite("centernet.bin", [](std::vector<char>& b) { std::fill(b.begin() + 1000, b.begin() + 1100, char(0xff)); });
  expect_one_line(load_error(), "not finite");
}

TEST_F(DamagedModel, LongerWeights) {
  rewrite("centernet.bin", [](std::vector<char>& b) { b.resize(b.size() + 10); });
  expect_one_line(load_error(), "describes");
}

TEST_F(DamagedModel, MissingWeights) {
  fs::remove(dir / "centernet.bin");
  expect_one_line(load_error(), "cannot open");
}

TEST_F(DamagedModel, TruncatedJson) {
  rewrite("centernet.json", [](std::vector<char>& b) { b.resize(b.size() / 2); });
  expect_one_line(load_error(), "not valid JSON");
}

TEST_F(DamagedModel, JsonWithWrongShape) {
  rewrite("centernet.json", [](std::vector<char>& b) {
    std::string s(b.begin(), b.end());
    const std::string from = "Conv/Conv2D_weights\",\"shape\":[3,3,3,16]";
    const std::size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos);
    s.replace(at, from.size(), "Conv/Conv2D_weights\",\"shape\":[3,3,4,16]");
    b.assign(s.begin(), s.end());
  });
  expect_one_line(load_error(), "centernet");
}

TEST(MobileNetImport, CpuForwardTime288x512) {
  for (int threads : {1, 2}) {
    cpu::CpuBackend be(threads);
    MobileNetV3Backbone net(nn::Scope::root(be, 0), kModel.string());
    tensor::NoGradGuard ng;
    std::vector<float> img(3 * 288 * 512, 128.f);
    Tensor x = Tensor::from_host(be, {1, 3, 288, 512}, std::span<const float>(img));
    double best = 1e9;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      const BackboneFeatures f = net.forward(x);
      (void)f.stride4.to_host();
      best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("[ cpu, %d thread(s) ] forward 1x3x288x512: %.1f ms (best of 3)\n", threads, best);
  }
}

}  // namespace
}  // namespace trafficloc::backbone
