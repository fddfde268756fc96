// The verdict and the localizer's refusals: a large reprojection error or a camera outside the
// map is never ok; an image too small for the network and an inlier threshold that lets any
// match in are refused with a message.
#include <gtest/gtest.h>

#include "localize_fixture.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/localize/localizer.hpp"
#include "trafficloc/model/model_loading.hpp"

namespace trafficloc::localize {
namespace {

PoseEstimate pose_with(std::size_t inliers, double median_px) {
  PoseEstimate p;
  p.status = PoseStatus::ok;
  for (std::size_t i = 0; i < inliers; ++i) p.inliers.push_back(std::uint32_t(i));
  p.reprojection.median = median_px;
  return p;
}

PoseHypothesis hypothesis_with(int network_inliers, double similarity, int groups_in_image) {
  PoseHypothesis h;
  h.pose = pose_with(std::size_t(network_inliers), 1.0);
  h.score.similarity = similarity;
  h.score.groups_in_image = groups_in_image;
  return h;
}

TEST(Verdict, ScoredHypothesesNeedAMarginOverOtherCameraPoses) {
  const VerdictThresholds t;                            // ok: margin >= 3, >= 0.3 per group, >= 8 network inliers
  const PoseEstimate final_pose = pose_with(150, 2.0);  // guided re-matching: many inliers
  const PoseHypothesis strong = hypothesis_with(12, 60, 100);
  EXPECT_EQ(verdict_of_hypothesis(strong, 4.0, final_pose, 512).label, "ok");
  EXPECT_EQ(verdict_of_hypothesis(strong, t.ok_score_margin, final_pose, 512).label, "ok");  // at the threshold
  const Verdict ambiguous = verdict_of_hypothesis(strong, 0.3, final_pose, 512);
  EXPECT_EQ(ambiguous.label, "failed");
  EXPECT_NE(ambiguous.reason.find("score margin 0.30"), std::string::npos) << ambiguous.reason;
  EXPECT_EQ(verdict_of_hypothesis(strong, 2.0, final_pose, 512).label, "uncertain");
  EXPECT_EQ(verdict_of_hypothesis(hypothesis_with(12, 25, 100), 4.0, final_pose, 512).label, "uncertain");
  EXPECT_EQ(verdict_of_hypothesis(hypothesis_with(6, 60, 100), 4.0, final_pose, 512).label, "uncertain");
  EXPECT_EQ(verdict_of_hypothesis(strong, 4.0, pose_with(150, 30.0), 512).label, "failed");  // reprojection
  EXPECT_EQ(verdict_of_hypothesis(strong, 4.0, PoseEstimate{}, 512).label, "failed");
  // The thresholds come from the options.
  VerdictThresholds lenient = t;
  lenient.ok_score_margin = 0.8;
  lenient.failed_score_margin = 0.1;
  EXPECT_EQ(verdict_of_hypothesis(strong, 1.0, final_pose, 512, lenient).label, "ok");
  EXPECT_EQ(verdict_of_hypothesis(strong, 0.3, final_pose, 512, lenient).label, "uncertain");
}

TEST(Verdict, InliersShareAndReprojectionErrorAllCount) {
  const VerdictThresholds t;  // ok: >= 30 inliers, >= 25 %, median <= 0.6 % of the width
  EXPECT_EQ(verdict_of(pose_with(100, 2.0), 200, 512).label, "ok");
  // Every match an inlier, but a 104 px median (a threshold of 1e300 px): failed.
  const Verdict wide = verdict_of(pose_with(200, 104), 200, 512);
  EXPECT_EQ(wide.label, "failed");
  EXPECT_NE(wide.reason.find("reprojection"), std::string::npos) << wide.reason;
  EXPECT_EQ(verdict_of(pose_with(100, 30), 200, 512).label, "failed");      // 30-100 px: 1-2 m off
  EXPECT_EQ(verdict_of(pose_with(100, 4.0), 200, 512).label, "uncertain");  // between 0.6 and 1.2 %
  // The same errors at four times the resolution are the same share of the width.
  EXPECT_EQ(verdict_of(pose_with(100, 8.0), 200, 2048).label, "ok");
  EXPECT_EQ(verdict_of(pose_with(20, 2.0), 200, 512).label, "uncertain");  // too few for ok
  EXPECT_EQ(verdict_of(pose_with(11, 2.0), 200, 512).label, "failed");
  EXPECT_EQ(verdict_of(pose_with(40, 2.0), 400, 512).label, "uncertain");  // 10 % of the matches
  EXPECT_EQ(verdict_of(PoseEstimate{}, 10, 512).label, "failed");
  // The thresholds come from the options, not from the code.
  VerdictThresholds strict = t;
  strict.ok_inliers = 150;
  EXPECT_EQ(verdict_of(pose_with(100, 2.0), 200, 512, strict).label, "uncertain");
}

TEST(Verdict, CameraOutsideTheMap) {
  PreparedMap map;
  Tile t;
  t.min_corner = {0, 0, -10};
  t.size = 50;
  map.tiles.push_back(t);
  EXPECT_TRUE(camera_inside_map({25, 25, 7}, map, 25));
  EXPECT_TRUE(camera_inside_map({-20, 25, 7}, map, 25));
  EXPECT_FALSE(camera_inside_map({-30, 25, 7}, map, 25));
  EXPECT_FALSE(camera_inside_map({25, 25, 2000}, map, 25));  // kilometres away
  EXPECT_FALSE(camera_inside_map({25, 25, 7}, PreparedMap{}, 25));
}

TEST(Verdict, TinyImagesAndHugeThresholdsAreRefused) {
  const test::LocalizeFixture& f = test::localize_fixture();
  cpu::CpuBackend be(1);
  const auto net = model::load_model(be, f.untrained_model);
  const io::Dataset data(f.dataset);
  const io::IntersectionRecord rec = data.intersection(f.intersection);
  const PreparedMap map = prepare_map(net->config, data.map(rec));
  const auto message = [&](const RgbImage& image, const LocalizeOptions& o) {
    try {
      localize(*net, image, std::nullopt, map, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(RgbImage(1, 1), {}).find("the network needs at least"), std::string::npos);
  EXPECT_NE(message(RgbImage(16, 9), {}).find("the network needs at least"), std::string::npos);
  LocalizeOptions huge;
  huge.reprojection_threshold = 1e300;
  const RgbImage image = data.image(rec, std::size_t(f.image));
  EXPECT_NE(message(image, huge).find("exceeds 5 % of the image width"), std::string::npos) << message(image, huge);
}

}  // namespace
}  // namespace trafficloc::localize
