// The JSON that `trafficloc localize --json` writes (apps/localize_report.cpp):
// every field the command documents, checked against a hand-made localization
// with a known pose and against a real localization of the fixture's image.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "localize_fixture.hpp"
#include "localize_report.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/io/dataset.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/sim/capture_protocol.hpp"

namespace trafficloc::localize {
namespace {

constexpr double kDeg = M_PI / 180;

// A camera at `centre` looking along yaw (about z from +x), level, rolled by
// `roll` (right side down).
Pose rolled_camera(const Eigen::Vector3d& centre, double yaw, double roll) {
  const Eigen::Vector3d forward(std::cos(yaw), std::sin(yaw), 0), right0(std::sin(yaw), -std::cos(yaw), 0),
      down0(0, 0, -1);
  const Eigen::Vector3d right = std::cos(roll) * right0 + std::sin(roll) * down0, down = forward.cross(right);
  Pose p;
  p.R.row(0) = right.transpose();
  p.R.row(1) = down.transpose();
  p.R.row(2) = forward.transpose();
  p.t = -p.R * centre;
  return p;
}

Localization made_up(const Pose& T) {
  Localization r;
  r.ok = true;
  r.pose.status = PoseStatus::ok;
  r.pose.T_cam_world = T;
  r.pose.K = Intrinsics::from_hfov(640, 480, 80 * kDeg);
  r.pose.inliers = {0, 2, 3};
  r.pose.reprojection = {1.5, 1.25, 1.75, 3.0};
  finalise_pose_fields(r.pose);
  r.matches_all.pixels.resize(5);
  r.matches_all.points.resize(5);
  r.tiles = {{4, 9.5, 40, true, 3}, {1, 2.0, 12, true, 1}, {7, 0.5, 3, false, 0}};
  r.verdict = "uncertain";
  r.times = {120, 300, 40, 470};
  return r;
}

TEST(localize, JsonHasEveryFieldOfAKnownPose) {
  const Eigen::Vector3d c(12.5, -3.25, 7.0);
  for (const auto& [T, ypr] :
       std::vector<std::pair<Pose, Eigen::Vector3d>>{{sim::camera_pose(c, 30 * kDeg, 20 * kDeg), {30, 20, 0}},
                                                     {sim::camera_pose(c, -135 * kDeg, 15 * kDeg), {-135, 15, 0}},
                                                     {rolled_camera(c, 60 * kDeg, 5 * kDeg), {60, 0, 5}}}) {
    const Localization r = made_up(T);
    const nlohmann::json j = cli::localize_json(r, true, "some.model");
    // T_cam_world: 16 numbers, row-major (the translation in the last column,
    // [0 0 0 1] below).
    ASSERT_EQ(j["T_cam_world"].size(), 16u);
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) EXPECT_DOUBLE_EQ(j["T_cam_world"][4 * row + col].get<double>(), T.R(row, col));
      EXPECT_DOUBLE_EQ(j["T_cam_world"][4 * row + 3].get<double>(), T.t(row));
    }
    for (int col = 0; col < 4; ++col) EXPECT_EQ(j["T_cam_world"][12 + col].get<double>(), col == 3 ? 1.0 : 0.0);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(j["position"][a].get<double>(), c[a], 1e-9);
      EXPECT_NEAR(j["yaw_pitch_roll_deg"][a].get<double>(), ypr[a], 1e-9) << "axis " << a;
    }
    EXPECT_NEAR(j["focal"].get<double>(), r.pose.K.fx, 1e-12);
    EXPECT_EQ(j["focal_given"], true);
    ASSERT_EQ(j["intrinsics"].size(), 4u);
    EXPECT_DOUBLE_EQ(j["intrinsics"][2].get<double>(), r.pose.K.cx);
    EXPECT_DOUBLE_EQ(j["reprojection_px"]["mean"].get<double>(), 1.5);
    EXPECT_DOUBLE_EQ(j["reprojection_px"]["median"].get<double>(), 1.25);
    EXPECT_DOUBLE_EQ(j["reprojection_px"]["rms"].get<double>(), 1.75);
    EXPECT_DOUBLE_EQ(j["reprojection_px"]["max"].get<double>(), 3.0);
    EXPECT_EQ(j["inliers"], 3);
    EXPECT_EQ(j["matches"], 5);
    EXPECT_EQ(j["verdict"], "uncertain");
    EXPECT_EQ(j["ok"], true);
    EXPECT_EQ(j["model"], "some.model");
    // Inliers per tile, in ranking order, with the tile's index, score, groups
    // and use.
    ASSERT_EQ(j["tiles"].size(), 3u);
    EXPECT_EQ(j["tiles"][0]["tile"], 4);
    EXPECT_EQ(j["tiles"][0]["inliers"], 3);
    EXPECT_EQ(j["tiles"][1]["inliers"], 1);
    EXPECT_EQ(j["tiles"][2]["used"], false);
    EXPECT_DOUBLE_EQ(j["tiles"][0]["score"].get<double>(), 9.5);
    EXPECT_EQ(j["tiles"][1]["groups"], 12);
    EXPECT_DOUBLE_EQ(j["times_ms"]["image_encoder"].get<double>(), 120);
    EXPECT_DOUBLE_EQ(j["times_ms"]["tiles"].get<double>(), 300);
    EXPECT_DOUBLE_EQ(j["times_ms"]["pose"].get<double>(), 40);
    EXPECT_DOUBLE_EQ(j["times_ms"]["total"].get<double>(), 470);
  }
}

TEST(localize, JsonOfAFailedLocalizationSaysWhy) {
  Localization r;
  r.pose.reason = "too few matches (4)";
  r.verdict = "failed";
  const nlohmann::json j = cli::localize_json(r, false, "m");
  EXPECT_EQ(j["verdict"], "failed");
  EXPECT_EQ(j["ok"], false);
  EXPECT_EQ(j["reason"], "too few matches (4)");
  EXPECT_EQ(j["focal_given"], false);
  EXPECT_FALSE(j.contains("T_cam_world"));
  EXPECT_FALSE(j.contains("position"));
  for (const char* key : {"inliers", "matches", "tiles", "times_ms"}) EXPECT_TRUE(j.contains(key)) << key;
}

TEST(localize, JsonOfARealLocalization) {
  const test::LocalizeFixture& f = test::localize_fixture();
  cpu::CpuBackend be(1);
  const auto net = model::load_model(be, f.trained_model);
  const io::Dataset data(f.dataset);
  const io::IntersectionRecord rec = data.intersection(f.intersection);
  const std::size_t i = std::size_t(f.image);
  const PreparedMap map = prepare_map(net->config, data.map(rec));
  const Localization r = localize(*net, data.image(rec, i), std::nullopt,
                                  map);  // the focal estimated
  const nlohmann::json j = cli::localize_json(r, false, f.trained_model);
  ASSERT_TRUE(r.ok) << r.pose.reason;
  const std::set<std::string> keys = {"T_cam_world",
                                      "position",
                                      "yaw_pitch_roll_deg",
                                      "focal",
                                      "focal_given",
                                      "intrinsics",
                                      "reprojection_px",
                                      "inliers",
                                      "matches",
                                      "tiles",
                                      "times_ms",
                                      "verdict",
                                      "ok",
                                      "model",
                                      "score",
                                      "hypotheses"};
  for (const std::string& k : keys) EXPECT_TRUE(j.contains(k)) << k;
  // The score and the hypotheses it chose among: the chosen one first, with its score.
  ASSERT_FALSE(j["hypotheses"].empty());
  EXPECT_EQ(j["hypotheses"].size(), r.hypotheses.size());
  EXPECT_DOUBLE_EQ(j["hypotheses"][0]["score"].get<double>(), r.hypotheses.front().score.total);
  EXPECT_GT(j["score"]["groups_in_image"].get<int>(), 0);
  const std::set<std::string> verdicts = {"ok", "uncertain", "failed"};
  EXPECT_TRUE(verdicts.count(j["verdict"].get<std::string>()));
  // The position is the centre of T_cam_world; the estimated focal is the one
  // in the intrinsics.
  Eigen::Matrix4d m;
  for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = j["T_cam_world"][k].get<double>();
  const Eigen::Vector3d centre = -m.topLeftCorner<3, 3>().transpose() * m.topRightCorner<3, 1>();
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(j["position"][a].get<double>(), centre[a], 1e-9);
  EXPECT_DOUBLE_EQ(j["focal"].get<double>(), j["intrinsics"][0].get<double>());
  // One entry per map tile; the used ones carry their own solve's inliers.
  ASSERT_EQ(j["tiles"].size(), map.tiles.size());
  int used = 0;
  for (const auto& t : j["tiles"]) {
    for (const char* k : {"tile", "score", "groups", "used", "inliers"}) EXPECT_TRUE(t.contains(k)) << k;
    if (t["used"].get<bool>()) {
      ++used;
      EXPECT_LE(t["inliers"].get<int>(), t["groups"].get<int>());
    } else {
      EXPECT_EQ(t["inliers"], 0);
    }
  }
  EXPECT_EQ(used, std::min<int>(3, int(map.tiles.size())));
  // The stages are parts of the total.
  const auto& tm = j["times_ms"];
  for (const char* k : {"image_encoder", "tiles", "pose", "total"}) EXPECT_GT(tm[k].get<double>(), 0) << k;
  EXPECT_GE(tm["total"].get<double>(),
            tm["image_encoder"].get<double>() + tm["tiles"].get<double>() + tm["pose"].get<double>());
}

}  // namespace
}  // namespace trafficloc::localize
