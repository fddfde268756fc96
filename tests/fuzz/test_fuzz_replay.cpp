// The fuzz targets' seeds replayed deterministically: every parser entry (fuzz_entries.hpp)
// over its generated seeds, each truncated at many lengths and with bytes flipped. Valid seeds
// must be accepted and the broken ones refused as they are; no input may end in anything but
// acceptance or a one-line trafficloc::Error (another exception fails the test, a crash or a
// sanitizer report ends it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "fuzz_entries.hpp"
#include "seeds.hpp"

namespace trafficloc::fuzz {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

fs::path work_dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("trafficloc_fuzz_replay_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// The mutations of a seed: truncations at every length up to 64 bytes and at 48 lengths spread
// over the rest, then 96 flips (one bit, or the whole byte) at positions from a fixed LCG.
std::vector<Bytes> mutations(const Bytes& seed, std::uint64_t salt) {
  std::vector<Bytes> out;
  const std::size_t n = seed.size();
  for (std::size_t len = 0; len < std::min<std::size_t>(n, 64); ++len) out.emplace_back(seed.begin(), seed.begin() + len);
  if (n > 64)
    for (std::size_t k = 0; k < 48; ++k) {
      const std::size_t len = 64 + (n - 64) * k / 48;
      out.emplace_back(seed.begin(), seed.begin() + len);
    }
  std::uint64_t state = 0x9e3779b97f4a7c15ull ^ salt;
  for (int k = 0; k < 96 && n > 0; ++k) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    Bytes b = seed;
    const std::size_t at = std::size_t(state >> 33) % n;
    b[at] ^= (k % 3 == 0) ? 0xff : std::uint8_t(1u << ((state >> 20) & 7));
    out.push_back(std::move(b));
  }
  return out;
}

class FuzzReplay : public ::testing::TestWithParam<std::string> {};

// One input: the entry must return, and a refusal must come with a one-line message.
void replay(const std::string& target, const Bytes& input, const std::string& what, bool* accepted = nullptr) {
  bool ok = false;
  try {
    ok = run_target(target, input.data(), input.size());
  } catch (const std::exception& e) {
    ADD_FAILURE() << target << " " << what << " (" << input.size() << " bytes): escaped exception: " << e.what();
    return;
  }
  if (!ok) {
    EXPECT_FALSE(last_error().empty()) << target << " " << what;
    EXPECT_EQ(last_error().find('\n'), std::string::npos) << target << " " << what << ": " << last_error();
  }
  if (accepted) *accepted = ok;
}

TEST_P(FuzzReplay, SeedsAndMutationsGiveAnAnswerOrAnError) {
  const std::string target = GetParam();
  const std::vector<Seed> seeds = make_seeds(target, work_dir().string());
  ASSERT_GE(seeds.size(), 4u);
  std::size_t valid = 0, runs = 0;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const Seed& s = seeds[i];
    bool accepted = false;
    replay(target, s.bytes, s.name, &accepted);
    EXPECT_EQ(accepted, s.valid) << target << " seed " << s.name << ": " << last_error();
    valid += s.valid;
    for (const Bytes& m : mutations(s.bytes, i)) {
      replay(target, m, s.name + " mutated");
      ++runs;
    }
  }
  EXPECT_GE(valid, 1u);
  EXPECT_GT(runs, 100u);
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzReplay, ::testing::ValuesIn(target_names()),
                         [](const auto& info) { return info.param; });

// The committed CenterNet model (4 MB of weights) as the TF.js entry's input, whole and damaged.
TEST(FuzzReplayLarge, CommittedTfjsModel) {
  const fs::path dir = fs::path(TRAFFICLOC_SOURCE_DIR) / "models" / "centernet";
  std::ifstream j(dir / "centernet.json", std::ios::binary), w(dir / "centernet.bin", std::ios::binary);
  ASSERT_TRUE(j && w);
  std::string json((std::istreambuf_iterator<char>(j)), std::istreambuf_iterator<char>());
  const std::string from = "\"centernet.bin\"";
  const std::size_t at = json.find(from);
  ASSERT_NE(at, std::string::npos);
  json.replace(at, from.size(), "\"w.bin\"");
  Bytes input(json.begin(), json.end());
  input.push_back(0);
  input.insert(input.end(), std::istreambuf_iterator<char>(w), std::istreambuf_iterator<char>());
  bool accepted = false;
  replay("tfjs", input, "centernet", &accepted);
  EXPECT_TRUE(accepted) << last_error();
  for (std::size_t len : {json.size() / 3, json.size() + 1 + 1000, input.size() - 1}) {
    replay("tfjs", Bytes(input.begin(), input.begin() + len), "centernet truncated", &accepted);
    EXPECT_FALSE(accepted) << len;
  }
}

}  // namespace
}  // namespace trafficloc::fuzz
