// The model file format: fp32 and fp16 round trips, the half converter, every kind of damaged
// file giving a one-line error that names the problem, atomic writes, and a training run that
// resumes from a checkpoint bit for bit.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/nn/adam.hpp"
#include "trafficloc/nn/checkpoint.hpp"
#include "trafficloc/nn/layers.hpp"
#include "trafficloc/nn/model_file.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::nn {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace tensor;

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

// The message of the trafficloc::Error that fn throws ("" if it throws nothing).
template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_ERROR(expr, part)                                        \
  do {                                                                  \
    const std::string msg_ = error_of([&] { (void)(expr); });           \
    EXPECT_NE(msg_.find(part), std::string::npos) << "message: '" << msg_ << "'"; \
    EXPECT_EQ(msg_.find('\n'), std::string::npos) << msg_;             \
  } while (0)

std::vector<unsigned char> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::vector<unsigned char>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// A file with the given header text and data, a correct prelude and a correct checksum: lets
// the tests reach the checks behind the checksum.
std::vector<unsigned char> craft(const std::string& header, std::size_t data_bytes, std::uint32_t version = 1,
                                 std::uint32_t storage = 0) {
  std::vector<unsigned char> b(24 + header.size());
  std::memcpy(b.data(), "TLMODEL\0", 8);
  std::memcpy(b.data() + 8, &version, 4);
  std::memcpy(b.data() + 12, &storage, 4);
  const std::uint64_t n = header.size();
  std::memcpy(b.data() + 16, &n, 8);
  std::memcpy(b.data() + 24, header.data(), header.size());
  b.resize((b.size() + 63) / 64 * 64 + data_bytes, 0);
  const std::uint64_t sum = fnv1a64(b.data(), b.size());
  b.resize(b.size() + 8);
  std::memcpy(b.data() + b.size() - 8, &sum, 8);
  return b;
}

class ModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("trafficloc_model_file_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Nothing but the named files in the directory (no temporary files left behind).
  std::vector<std::string> listing() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir_;
};

ModelFileContents sample_contents() {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.f, 2.f);
  ModelFileContents c;
  c.kind = "weights";
  c.config_json = R"({"preset": "small", "dim": 64, "heads": 4, "layers": [1, 2]})";
  c.tensors.push_back({"fusion.blocks.0.q.weight", {5, 7}, {}});
  for (int i = 0; i < 35; ++i) c.tensors.back().values.push_back(n(rng));
  c.tensors.push_back({"fusion.blocks.0.q.bias", {5}, {0.f, -0.f, 1e-40f, 3.4e38f, -1e-3f}});
  c.tensors.push_back({"empty", {0, 3}, {}});
  c.tensors.push_back({"scalar", {}, {42.5f}});
  return c;
}

TEST(HalfFloat, EdgeCases) {
  EXPECT_EQ(float_to_half(0.f), 0x0000);
  EXPECT_EQ(float_to_half(-0.f), 0x8000);
  EXPECT_EQ(float_to_half(1.f), 0x3c00);
  EXPECT_EQ(float_to_half(-2.f), 0xc000);
  EXPECT_EQ(float_to_half(65504.f), 0x7bff);      // largest half
  EXPECT_EQ(float_to_half(65519.f), 0x7bff);      // below the halfway point to 65536
  EXPECT_EQ(float_to_half(65520.f), 0x7c00);      // halfway, ties to even: infinity
  EXPECT_EQ(float_to_half(1e9f), 0x7c00);
  EXPECT_EQ(float_to_half(-1e9f), 0xfc00);
  EXPECT_EQ(float_to_half(std::numeric_limits<float>::infinity()), 0x7c00);
  EXPECT_EQ(float_to_half(-std::numeric_limits<float>::infinity()), 0xfc00);
  EXPECT_EQ(float_to_half(0x1p-14f), 0x0400);     // smallest normal
  EXPECT_EQ(float_to_half(0x1p-24f), 0x0001);     // smallest denormal
  EXPECT_EQ(float_to_half(1023 * 0x1p-24f), 0x03ff);
  EXPECT_EQ(float_to_half(1023.5f * 0x1p-24f), 0x0400);  // tie rounds up into the normals
  EXPECT_EQ(float_to_half(0x1p-25f), 0x0000);     // tie between 0 and 2^-24: even
  EXPECT_EQ(float_to_half(-0x1p-25f), 0x8000);
  EXPECT_EQ(float_to_half(0x1.000002p-25f), 0x0001);
  EXPECT_EQ(float_to_half(3 * 0x1p-25f), 0x0002);  // tie between 1 and 2 units: even
  EXPECT_EQ(float_to_half(0x1p-26f), 0x0000);
  EXPECT_EQ(float_to_half(1e-45f), 0x0000);        // float denormal
  EXPECT_EQ(float_to_half(1.f + 0x1p-11f), 0x3c00);      // tie: even
  EXPECT_EQ(float_to_half(1.f + 3 * 0x1p-11f), 0x3c02);  // tie: even
  EXPECT_EQ(float_to_half(1.f + 0x1.2p-11f), 0x3c01);
  const std::uint16_t nan = float_to_half(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(nan & 0x7c00, 0x7c00);
  EXPECT_NE(nan & 0x03ff, 0);
  EXPECT_TRUE(std::isnan(half_to_float(nan)));
  // A signalling NaN with only low payload bits stays a NaN.
  EXPECT_TRUE(std::isnan(half_to_float(float_to_half(std::bit_cast<float>(0x7f800001u)))));
  EXPECT_TRUE(std::signbit(half_to_float(float_to_half(-std::numeric_limits<float>::quiet_NaN()))));
  EXPECT_EQ(half_to_float(0x0001), 0x1p-24f);
  EXPECT_EQ(half_to_float(0x8001), -0x1p-24f);
  EXPECT_EQ(half_to_float(0x7bff), 65504.f);
  EXPECT_EQ(bits(half_to_float(0x8000)), 0x80000000u);
  EXPECT_TRUE(std::isinf(half_to_float(0xfc00)) && half_to_float(0xfc00) < 0);
}

TEST(HalfFloat, EveryHalfRoundTripsExactly) {
  for (std::uint32_t h = 0; h < 0x10000; ++h) {
    const float f = half_to_float(static_cast<std::uint16_t>(h));
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(half_to_float(float_to_half(f))));
      continue;
    }
    ASSERT_EQ(float_to_half(f), h) << std::hex << h;
  }
}

// Random floats round to the nearest half, ties to even (checked against the neighbours).
TEST(HalfFloat, RoundsToNearestEven) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<std::uint32_t> exponent(90, 145), mantissa(0, 0x7fffff), sign(0, 1);
  for (int i = 0; i < 200000; ++i) {
    const float f = std::bit_cast<float>((sign(rng) << 31) | (exponent(rng) << 23) | mantissa(rng));
    const std::uint16_t h = float_to_half(f);
    const double err = std::abs(double(half_to_float(h)) - f);
    if ((h & 0x7fff) == 0x7c00) {
      ASSERT_GE(std::abs(f), 65520.f) << f;
      continue;
    }
    for (int step : {-1, 1}) {
      const int mag = (h & 0x7fff) + step;
      if (mag < 0 || mag >= 0x7c00) continue;
      const float nb = half_to_float(static_cast<std::uint16_t>((h & 0x8000) | mag));
      const double nerr = std::abs(double(nb) - f);
      ASSERT_LE(err, nerr) << f;
      if (err == nerr) {
        ASSERT_EQ(h & 1, 0) << "tie not to even: " << f;
      }
    }
  }
}

TEST_F(ModelFile, F32RoundTripIsBitExact) {
  ModelFileContents c = sample_contents();
  c.tensors[1].values.push_back(std::numeric_limits<float>::quiet_NaN());
  c.tensors[1].values.push_back(-std::numeric_limits<float>::infinity());
  c.tensors[1].shape = {7};
  write_model_file(path("w.tlm"), c, Storage::f32);
  EXPECT_EQ(listing(), (std::vector<std::string>{"w.tlm"}));
  const ModelFileContents r = read_model_file(path("w.tlm"));
  EXPECT_EQ(r.kind, "weights");
  EXPECT_EQ(json::parse(r.config_json), json::parse(c.config_json));
  EXPECT_EQ(r.state_json, "");
  ASSERT_EQ(r.tensors.size(), c.tensors.size());
  for (std::size_t i = 0; i < c.tensors.size(); ++i) {
    EXPECT_EQ(r.tensors[i].name, c.tensors[i].name);
    EXPECT_EQ(r.tensors[i].shape, c.tensors[i].shape);
    ASSERT_EQ(r.tensors[i].values.size(), c.tensors[i].values.size());
    for (std::size_t k = 0; k < c.tensors[i].values.size(); ++k)
      EXPECT_EQ(bits(r.tensors[i].values[k]), bits(c.tensors[i].values[k])) << c.tensors[i].name << " " << k;
  }
  // The layout: magic, version 1, storage 0, then the header; the size is a checksum past a
  // 64-byte multiple.
  const std::vector<unsigned char> b = read_bytes(path("w.tlm"));
  EXPECT_EQ(std::memcmp(b.data(), "TLMODEL\0", 8), 0);
  EXPECT_EQ(b[8], 1);
  EXPECT_EQ(b[12], 0);
  EXPECT_EQ((b.size() - 8) % 64, 0u);
}

TEST_F(ModelFile, F16RoundTripIsWithinHalfPrecision) {
  ModelFileContents c = sample_contents();
  c.kind = "checkpoint";
  c.state_json = R"({"step": 1200, "epoch": 3, "rng": [18446744073709551615, 7]})";
  c.tensors.push_back({"exact", {6}, {0.5f, -3.25f, 1024.f, 0x1p-24f, 65504.f, -0.f}});
  write_model_file(path("h.tlm"), c, Storage::f16);
  const ModelFileContents r = read_model_file(path("h.tlm"));
  EXPECT_EQ(r.kind, "checkpoint");
  EXPECT_EQ(json::parse(r.state_json), json::parse(c.state_json));
  EXPECT_EQ(json::parse(r.state_json)["rng"][0].get<std::uint64_t>(), 18446744073709551615ull);
  ASSERT_EQ(r.tensors.size(), c.tensors.size());
  const std::vector<float>& q = c.tensors[0].values;
  for (std::size_t k = 0; k < q.size(); ++k)
    EXPECT_NEAR(r.tensors[0].values[k], q[k], std::abs(q[k]) * 0x1p-11f + 0x1p-25f) << k;
  EXPECT_EQ(r.tensors[1].values[2], 0.f);          // 1e-40 is below half's range
  EXPECT_TRUE(std::isinf(r.tensors[1].values[3]));  // 3.4e38 overflows to infinity
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(bits(r.tensors.back().values[k]), bits(c.tensors.back().values[k]));
  EXPECT_EQ(read_bytes(path("h.tlm"))[12], 1);
}

TEST_F(ModelFile, MissingUnreadableAndForeignFiles) {
  EXPECT_ERROR(read_model_file(path("nope.tlm")), "cannot open model file");
  EXPECT_ERROR(read_model_file(path("nope.tlm")), "No such file");
  EXPECT_ERROR(read_model_file(dir_.string()), "not a regular file");
  std::vector<unsigned char> garbage(1000);
  std::mt19937 rng(5);
  for (auto& c : garbage) c = static_cast<unsigned char>(rng());
  write_bytes(path("g"), garbage);
  EXPECT_ERROR(read_model_file(path("g")), "not a trafficloc model file (bad magic)");
  write_bytes(path("short"), {'P', 'K'});
  EXPECT_ERROR(read_model_file(path("short")), "bad magic");
  // The right prelude with an absurd header length: rejected against the file size, no allocation.
  std::vector<unsigned char> b = craft("{}", 0);
  const std::uint64_t huge = std::numeric_limits<std::uint64_t>::max() - 3;
  std::memcpy(b.data() + 16, &huge, 8);
  write_bytes(path("huge"), b);
  EXPECT_ERROR(read_model_file(path("huge")), "truncated");
}

TEST_F(ModelFile, TruncatedFilesSayExpectedAndActualSize) {
  write_model_file(path("w.tlm"), sample_contents(), Storage::f32);
  const std::vector<unsigned char> full = read_bytes(path("w.tlm"));
  const std::size_t n = full.size();
  for (std::size_t len : {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{23}, std::size_t{24},
                          std::size_t{60}, n / 2, n - 9, n - 8, n - 1}) {
    write_bytes(path("t.tlm"), std::vector<unsigned char>(full.begin(), full.begin() + static_cast<long>(len)));
    const std::string msg = error_of([&] { read_model_file(path("t.tlm")); });
    EXPECT_NE(msg.find("truncated"), std::string::npos) << len << ": " << msg;
    EXPECT_NE(msg.find("file has " + std::to_string(len)), std::string::npos) << len << ": " << msg;
  }
  write_bytes(path("t.tlm"), std::vector<unsigned char>(full.begin(), full.end() - 1));
  EXPECT_ERROR(read_model_file(path("t.tlm")), "expected " + std::to_string(n) + " bytes, file has " + std::to_string(n - 1));
  std::vector<unsigned char> longer = full;
  longer.push_back(0);
  write_bytes(path("t.tlm"), longer);
  EXPECT_ERROR(read_model_file(path("t.tlm")), "unexpected bytes after the data");
}

TEST_F(ModelFile, CorruptedBytesFailTheChecksum) {
  write_model_file(path("w.tlm"), sample_contents(), Storage::f32);
  const std::vector<unsigned char> full = read_bytes(path("w.tlm"));
  const std::string text(full.begin(), full.end());
  const std::size_t name_at = text.find("fusion.blocks.0.q.weight");
  const std::size_t brace_at = text.find('{', 24);
  ASSERT_NE(name_at, std::string::npos);
  std::uint64_t header_bytes = 0;
  std::memcpy(&header_bytes, full.data() + 16, 8);
  const std::size_t data_at = (24 + header_bytes + 63) / 64 * 64 + 5;
  // A byte of tensor data, a letter of a name (still valid JSON), a brace (invalid JSON), the
  // header length, the storage code and the checksum itself.
  for (std::size_t at : {data_at, name_at + 3, brace_at, std::size_t{16}, std::size_t{12}, full.size() - 2}) {
    std::vector<unsigned char> b = full;
    b[at] ^= 0x10;
    write_bytes(path("c.tlm"), b);
    EXPECT_ERROR(read_model_file(path("c.tlm")), "checksum mismatch (file corrupted)");
  }
}

TEST_F(ModelFile, WrongMagicAndVersion) {
  write_model_file(path("w.tlm"), sample_contents(), Storage::f32);
  std::vector<unsigned char> b = read_bytes(path("w.tlm"));
  b[2] = 'X';
  write_bytes(path("m.tlm"), b);
  EXPECT_ERROR(read_model_file(path("m.tlm")), "not a trafficloc model file (bad magic)");
  b = read_bytes(path("w.tlm"));
  const std::uint32_t v99 = 99;
  std::memcpy(b.data() + 8, &v99, 4);
  write_bytes(path("v.tlm"), b);
  EXPECT_ERROR(read_model_file(path("v.tlm")), "unsupported format version 99 (this build reads version 1)");
  write_bytes(path("s.tlm"), craft(R"({"kind": "weights", "data_bytes": 0, "tensors": []})", 0, 1, 7));
  EXPECT_ERROR(read_model_file(path("s.tlm")), "unknown storage code 7");
}

TEST_F(ModelFile, MalformedHeadersBehindAValidChecksum) {
  write_bytes(path("j.tlm"), craft(R"({"kind": "weights", "data_bytes": 0, "tensors": [)", 0));
  EXPECT_ERROR(read_model_file(path("j.tlm")), "malformed JSON header");
  write_bytes(path("j.tlm"), craft(R"([1, 2])", 0));
  EXPECT_ERROR(read_model_file(path("j.tlm")), "malformed JSON header");
  write_bytes(path("j.tlm"), craft(R"({"kind": "weights", "tensors": []})", 0));
  EXPECT_ERROR(read_model_file(path("j.tlm")), "malformed JSON header: no 'data_bytes'");
  write_bytes(path("j.tlm"), craft(R"({"kind": 3, "data_bytes": 0, "tensors": []})", 0));
  EXPECT_ERROR(read_model_file(path("j.tlm")), "no 'kind'");
  write_bytes(path("j.tlm"), craft(R"({"kind": "weights", "data_bytes": 0, "tensors": {}})", 0));
  EXPECT_ERROR(read_model_file(path("j.tlm")), "no 'tensors' array");
  write_bytes(path("j.tlm"), craft(R"({"kind": "weights", "data_bytes": -64, "tensors": []})", 0));
  EXPECT_ERROR(read_model_file(path("j.tlm")), "negative 'data_bytes'");
}

TEST_F(ModelFile, InconsistentTensorTables) {
  const auto table = [&](const std::string& tensors, std::size_t data = 64) {
    write_bytes(path("t.tlm"), craft(R"({"kind": "weights", "data_bytes": )" + std::to_string(data) +
                                         R"(, "tensors": [)" + tensors + "]}",
                                     data));
    return error_of([&] { read_model_file(path("t.tlm")); });
  };
  const std::string ok = R"({"name": "a", "shape": [2, 3], "offset": 0, "bytes": 24})";
  EXPECT_EQ(table(ok), "");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"name": "a", "shape": [2, -3], "offset": 0, "bytes": 24})", "negative dimension"},
      {R"({"name": "a", "shape": [2, "3"], "offset": 0, "bytes": 24})", "not a list of integers"},
      {R"({"name": "a", "shape": [2, 3.5], "offset": 0, "bytes": 24})", "not a list of integers"},
      {R"({"name": "a", "shape": [2, 3], "offset": -8, "bytes": 24})", "negative 'offset'"},
      {R"({"name": "a", "shape": [2, 3], "offset": 0, "bytes": -24})", "negative 'bytes'"},
      {R"({"name": "a", "shape": [2, 3], "offset": 0, "bytes": 20})", "20 bytes for shape [2, 3] (expected 24)"},
      {R"({"name": "a", "shape": [2, 3], "offset": 48, "bytes": 24})", "outside the 64-byte data section"},
      {R"({"name": "a", "shape": [2, 3], "offset": 18446744073709551615, "bytes": 24})", "outside"},
      {R"({"name": "a", "shape": [4294967296, 4294967296, 16], "offset": 0, "bytes": 0})", "does not fit"},
      {R"({"name": "a", "shape": [99999999999999999999], "offset": 0, "bytes": 0})", "not a list of integers"},
      {R"({"name": "a", "shape": [100], "offset": 0, "bytes": 400})", "does not fit"},
      {R"({"name": "a", "offset": 0, "bytes": 24})", "has no shape"},
      {R"({"shape": [1], "offset": 0, "bytes": 4})", "entry 0 has no name"},
      {ok + ", " + ok, "duplicate tensor name 'a'"},
      {R"(7)", "entry 0 is not an object"},
  };
  for (const auto& [entry, part] : cases) {
    const std::string msg = table(entry);
    EXPECT_NE(msg.find("tensor table inconsistent"), std::string::npos) << entry << ": " << msg;
    EXPECT_NE(msg.find(part), std::string::npos) << entry << ": " << msg;
  }
}

TEST_F(ModelFile, WritesAreAtomic) {
  write_model_file(path("w.tlm"), sample_contents(), Storage::f32);
  const std::vector<unsigned char> before = read_bytes(path("w.tlm"));
  // Invalid contents: throws, the old file stays as it was.
  ModelFileContents bad = sample_contents();
  bad.tensors[0].values.pop_back();
  EXPECT_ERROR(write_model_file(path("w.tlm"), bad, Storage::f32), "has 34 values");
  bad = sample_contents();
  bad.config_json = "{not json";
  EXPECT_ERROR(write_model_file(path("w.tlm"), bad, Storage::f32), "config_json is not valid JSON");
  bad = sample_contents();
  bad.tensors.push_back(bad.tensors[0]);
  EXPECT_ERROR(write_model_file(path("w.tlm"), bad, Storage::f32), "duplicate tensor");
  bad = sample_contents();
  bad.kind = "weigths";
  EXPECT_ERROR(write_model_file(path("w.tlm"), bad, Storage::f32), "kind must be");
  EXPECT_EQ(read_bytes(path("w.tlm")), before);
  // A path in a missing directory: throws and creates nothing.
  EXPECT_ERROR(write_model_file(path("missing/w.tlm"), sample_contents(), Storage::f32), "cannot create model file");
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
  // The rename fails (the target is a directory) after the data is written: the temporary file
  // is removed.
  fs::create_directories(dir_ / "d.tlm" / "x");
  EXPECT_ERROR(write_model_file(path("d.tlm"), sample_contents(), Storage::f32), "cannot replace model file");
  EXPECT_EQ(listing(), (std::vector<std::string>{"d.tlm", "w.tlm"}));
  // Overwriting works and leaves no temporary file.
  write_model_file(path("w.tlm"), sample_contents(), Storage::f16);
  EXPECT_EQ(listing(), (std::vector<std::string>{"d.tlm", "w.tlm"}));
  EXPECT_EQ(read_model_file(path("w.tlm")).tensors.size(), 4u);
}

// Two linear layers; "scale" and "offset" exercise a parameter and a buffer outside the layers.
struct Net : Module {
  Net(const Scope& s, int64_t hidden = 16) : Module(s), fc1(child("fc1"), 3, hidden), fc2(child("fc2"), hidden, 1) {
    parameter(scale, "scale", {1}, Init::constant(1.f));
    buffer(offset, "offset", Tensor::full(backend(), {1}, 0.25));
  }
  Tensor operator()(const Tensor& x) const { return mul(fc2(gelu(fc1(x))), scale); }
  Linear fc1, fc2;
  Tensor scale, offset;
};

std::vector<std::uint32_t> weight_bits(const Module& m) {
  std::vector<std::uint32_t> out;
  for (const TensorRecord& r : snapshot(m))
    for (float v : r.values) out.push_back(bits(v));
  return out;
}

TEST_F(ModelFile, WeightsRoundTripThroughAModule) {
  cpu::CpuBackend be(1);
  Net a(Scope::root(be, 1)), b(Scope::root(be, 2));
  ASSERT_NE(weight_bits(a), weight_bits(b));
  const std::vector<TensorRecord> s = snapshot(a);
  std::vector<std::string> names;
  for (const TensorRecord& r : s) names.push_back(r.name);
  EXPECT_EQ(names, (std::vector<std::string>{"scale", "fc1.weight", "fc1.bias", "fc2.weight", "fc2.bias", "offset"}));
  write_model_file(path("w.tlm"), {"weights", R"({"hidden": 16})", s, ""}, Storage::f32);
  load_weights(b, read_model_file(path("w.tlm")).tensors);
  EXPECT_EQ(weight_bits(a), weight_bits(b));
  // fp16 weights load within half precision.
  write_model_file(path("h.tlm"), {"weights", "", s, ""}, Storage::f16);
  Net c(Scope::root(be, 3));
  load_weights(c, read_model_file(path("h.tlm")).tensors);
  const std::vector<float> w = a.fc1.weight.to_host(), wc = c.fc1.weight.to_host();
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_NEAR(wc[i], w[i], std::abs(w[i]) * 0x1p-11f);
}

TEST_F(ModelFile, LoadWeightsNamesTheMismatch) {
  cpu::CpuBackend be(1);
  Net a(Scope::root(be, 1)), wide(Scope::root(be, 2), 32);
  const std::vector<std::uint32_t> before = weight_bits(wide);
  EXPECT_ERROR(load_weights(wide, snapshot(a)), "tensor 'fc1.weight': file has [16, 3], model wants [32, 3]");
  std::vector<TensorRecord> s = snapshot(a);
  s.erase(s.begin() + 2);
  EXPECT_ERROR(load_weights(a, s), "missing tensor 'fc1.bias'");
  s = snapshot(a);
  s.push_back({"fc3.weight", {1}, {0.f}});
  EXPECT_ERROR(load_weights(a, s), "unexpected tensor 'fc3.weight'");
  s = snapshot(a);
  s.push_back(s[0]);
  EXPECT_ERROR(load_weights(a, s), "duplicate tensor 'scale'");
  EXPECT_EQ(weight_bits(wide), before);  // a failed load changes nothing
}

// A fixed toy regression: y = sin(x0) + x1 x2 over 32 samples, host MSE seeded into backward.
void train(Net& net, Adam& adam, int steps) {
  Backend& be = net.backend();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> x(32 * 3), y(32);
  for (float& v : x) v = u(rng);
  for (int i = 0; i < 32; ++i) y[i] = std::sin(x[3 * i]) + x[3 * i + 1] * x[3 * i + 2];
  const Tensor xt = Tensor::from_host(be, {32, 3}, std::span<const float>(x));
  for (int s = 0; s < steps; ++s) {
    adam.zero_grad();
    const Tensor out = net(xt);
    const std::vector<float> o = out.to_host();
    std::vector<float> g(32);
    for (int i = 0; i < 32; ++i) g[i] = 2.f * (o[i] - y[i]) / 32.f;
    backward({{out, Tensor::from_host(be, {32, 1}, std::span<const float>(g))}});
    adam.step();
  }
}

TEST_F(ModelFile, ResumedTrainingMatchesStraightTrainingBitForBit) {
  cpu::CpuBackend be(1);
  AdamOptions opt;
  opt.lr = 1e-2f;
  opt.weight_decay = 1e-3f;
  opt.decoupled = true;

  Net straight(Scope::root(be, 7));
  Adam straight_adam(straight.parameters(), opt);
  train(straight, straight_adam, 20);

  Net first(Scope::root(be, 7));
  Adam first_adam(first.parameters(), opt);
  train(first, first_adam, 10);
  const std::string config = R"({"preset": "toy", "hidden": 16})";
  save_checkpoint(path("ck.tlm"), first, first_adam, config, R"({"step": 10, "epoch": 0})");
  EXPECT_EQ(listing(), (std::vector<std::string>{"ck.tlm"}));

  // A fresh model with other initial weights and a fresh optimizer.
  Net resumed(Scope::root(be, 99));
  Adam resumed_adam(resumed.parameters(), opt);
  const std::string state = load_checkpoint(path("ck.tlm"), resumed, resumed_adam);
  EXPECT_EQ(json::parse(state), json::parse(R"({"step": 10, "epoch": 0})"));
  EXPECT_EQ(json::parse(read_model_file(path("ck.tlm")).config_json), json::parse(config));
  EXPECT_EQ(resumed_adam.steps(), 10);
  EXPECT_EQ(weight_bits(resumed), weight_bits(first));
  train(resumed, resumed_adam, 10);
  EXPECT_EQ(weight_bits(resumed), weight_bits(straight));
  EXPECT_NE(weight_bits(resumed), weight_bits(first));  // it did train
}

TEST_F(ModelFile, CheckpointsCheckKindAndOptimizer) {
  cpu::CpuBackend be(1);
  Net net(Scope::root(be, 1));
  Adam adam(net.parameters(), AdamOptions{});
  write_model_file(path("w.tlm"), {"weights", "", snapshot(net), ""}, Storage::f32);
  EXPECT_ERROR(load_checkpoint(path("w.tlm"), net, adam), "not a checkpoint");
  save_checkpoint(path("ck.tlm"), net, adam, "", "");
  EXPECT_EQ(read_model_file(path("ck.tlm")).kind, "checkpoint");
  EXPECT_EQ(read_bytes(path("ck.tlm"))[12], 0);  // always fp32
  // An optimizer over part of the model does not fit the saved one.
  Net other(Scope::root(be, 2));
  Adam partial(other.fc1.parameters(), AdamOptions{});
  EXPECT_ERROR(load_checkpoint(path("ck.tlm"), other, partial), "optimizer tensors for 2 parameters");
  // An optimizer over tensors outside the model.
  Net stranger(Scope::root(be, 3));
  Adam foreign(stranger.parameters(), AdamOptions{});
  EXPECT_ERROR(load_checkpoint(path("ck.tlm"), other, foreign), "optimizer parameter 0 is not a parameter of the model");
  Net wide(Scope::root(be, 4), 8);
  Adam wide_adam(wide.parameters(), AdamOptions{});
  EXPECT_ERROR(load_checkpoint(path("ck.tlm"), wide, wide_adam), "model wants [8, 3]");
}

TEST_F(ModelFile, CheckpointsLeaveOutFrozenParametersAndCheckThemOnResume) {
  cpu::CpuBackend be(1);
  Net net(Scope::root(be, 1));
  net.fc1.set_frozen(true);  // a pretrained part the model rebuilds from its own files
  Adam adam(net.parameters(), AdamOptions{});
  train(net, adam, 3);
  save_checkpoint(path("ck.tlm"), net, adam, "", R"({"step": 3})");
  const ModelFileContents c = read_model_file(path("ck.tlm"));
  for (const TensorRecord& r : c.tensors) EXPECT_EQ(r.name.find("fc1."), std::string::npos) << r.name;
  // The same frozen values (same seed): resumes to the same weights, the state unchanged.
  Net same(Scope::root(be, 1));
  same.fc1.set_frozen(true);
  Adam same_adam(same.parameters(), AdamOptions{});
  EXPECT_EQ(json::parse(load_checkpoint(path("ck.tlm"), same, same_adam)), json::parse(R"({"step": 3})"));
  EXPECT_EQ(weight_bits(same), weight_bits(net));
  // Other frozen values: refused, nothing loaded.
  Net other(Scope::root(be, 2));
  other.fc1.set_frozen(true);
  Adam other_adam(other.parameters(), AdamOptions{});
  const auto before = weight_bits(other);
  EXPECT_ERROR(load_checkpoint(path("ck.tlm"), other, other_adam), "frozen parameters");
  EXPECT_EQ(weight_bits(other), before);
}

}  // namespace
}  // namespace trafficloc::nn
