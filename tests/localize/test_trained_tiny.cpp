// End to end: a tiny network trained briefly on one image of a generated
// intersection (localize_fixture.cpp) recovers that image's known pose through
// the whole path (every tile of the map, ranking, matching, multi-tile PnP),
// with the given focal and with the focal estimated, and does better than the
// same network untrained.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "localize_fixture.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/localize/localizer.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/pose/metrics.hpp"

namespace trafficloc::localize {
namespace {

struct Outcome {
  bool ok = false;
  PoseErrors errors;
  std::string verdict;
  int inliers = 0, matches = 0;
};

Outcome localize_fixture_image(const std::string& model_path, bool focal_given) {
  const test::LocalizeFixture& f = test::localize_fixture();
  cpu::CpuBackend be(1);
  const auto net = model::load_model(be, model_path);
  const io::Dataset data(f.dataset);
  const io::IntersectionRecord rec = data.intersection(f.intersection);
  const io::ImageRecord& ir = rec.images[std::size_t(f.image)];
  const PreparedMap map = prepare_map(net->config, data.map(rec));
  const Localization r = localize(*net, data.image(rec, std::size_t(f.image)),
                                  focal_given ? std::optional<Intrinsics>(ir.K) : std::nullopt, map);
  Outcome o;
  o.ok = r.ok;
  o.verdict = r.verdict;
  o.inliers = int(r.pose.inlier_count());
  o.matches = int(r.matches_all.pixels.size());
  if (r.ok) o.errors = pose_errors(ir.T_cam_world, r.pose.T_cam_world);
  const std::string errors =
      r.ok ? "RRE " + std::to_string(o.errors.rre_euler_deg) + " deg, RTE " + std::to_string(o.errors.rte_m) + " m"
           : "no pose (" + r.pose.reason + ")";
  std::printf("%s model, focal %s: verdict %s, %d of %d matches inliers, %s\n",
              model_path == f.trained_model ? "trained" : "untrained", focal_given ? "given" : "estimated",
              r.verdict.c_str(), o.inliers, o.matches, errors.c_str());
  return o;
}

// Worse than `a`: no pose, or a larger error in both rotation and translation.
bool worse(const Outcome& b, const Outcome& a) {
  return !b.ok || (b.errors.rre_euler_deg > a.errors.rre_euler_deg && b.errors.rte_m > a.errors.rte_m);
}

TEST(localize, TrainedTinyModelRecoversTheKnownPose) {
  const test::LocalizeFixture& f = test::localize_fixture();
  if (f.train_seconds > 0) std::printf("tiny model trained in %.1f s\n", f.train_seconds);
  for (const bool focal_given : {true, false}) {
    const Outcome trained = localize_fixture_image(f.trained_model, focal_given);
    ASSERT_TRUE(trained.ok);
    EXPECT_LT(trained.errors.rre_euler_deg, 2.0);
    EXPECT_LT(trained.errors.rte_m, 0.5);
    EXPECT_NE(trained.verdict, "failed");
    const Outcome untrained = localize_fixture_image(f.untrained_model, focal_given);
    EXPECT_TRUE(worse(untrained, trained)) << "the untrained network localizes as well as the trained one";
    EXPECT_GT(trained.inliers, untrained.inliers);
  }
}

}  // namespace
}  // namespace trafficloc::localize
