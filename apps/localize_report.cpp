#include "localize_report.hpp"

#include <cmath>

#include "bench_util.hpp"

namespace trafficloc::cli {

Eigen::Vector3d yaw_pitch_roll_deg(const Pose& T) {
  const CameraAttitude a = camera_attitude(T);
  return {a.heading_deg, a.pitch_deg, a.roll_deg};
}

std::string localize_summary(const localize::Localization& r, bool focal_given) {
  std::string s;
  if (r.ok) {
    const Eigen::Vector3d c = r.pose.centre, ypr = yaw_pitch_roll_deg(r.pose.T_cam_world);
    s += format("position      %.2f %.2f %.2f m\n", c.x(), c.y(), c.z());
    s += format("yaw/pitch/roll %.2f %.2f %.2f deg\n", ypr.x(), ypr.y(), ypr.z());
    s += format("focal         %.1f px (%s)\n", r.pose.focal, focal_given ? "given" : "estimated");
    s += format("inliers       %zu of %zu matches, reprojection median %.2f px\n", r.pose.inlier_count(),
                r.matches_all.pixels.size(), r.pose.reprojection.median);
  } else {
    s += "no pose: " + r.pose.reason + "\n";
  }
  s += "tiles        ";
  for (const auto& t : r.tiles)
    if (t.used) s += format(" #%d (score %.1f, %d groups, %d inliers)", t.tile, t.score, t.groups, t.inliers);
  s += "\n";
  s += format("time          %.0f ms (image encoder %.0f, tiles %.0f, pose %.0f)\n", r.times.total_ms,
              r.times.image_encoder_ms, r.times.tiles_ms, r.times.pose_ms);
  if (!r.hypotheses.empty())
    s += format("score         %.1f (similarity %.1f, in-frustum %.1f; best of %zu hypotheses, from %s)\n",
                r.score.total, r.score.similarity, r.score.frustum, r.hypotheses.size(),
                r.hypotheses.front().source.c_str());
  s += "verdict       " + r.verdict + (r.verdict_reason.empty() ? "" : " (" + r.verdict_reason + ")") + "\n";
  return s;
}

nlohmann::json localize_json(const localize::Localization& r, bool focal_given, const std::string& model_path) {
  using nlohmann::json;
  json j;
  j["verdict"] = r.verdict;
  j["verdict_reason"] = r.verdict_reason;
  j["ok"] = r.ok;
  j["model"] = model_path;
  if (r.ok) {
    const Eigen::Matrix4d m = r.pose.T_cam_world.matrix();
    std::vector<double> rows;
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 4; ++k) rows.push_back(m(i, k));
    const Eigen::Vector3d ypr = yaw_pitch_roll_deg(r.pose.T_cam_world);
    j["T_cam_world"] = rows;
    j["position"] = {r.pose.centre.x(), r.pose.centre.y(), r.pose.centre.z()};
    j["yaw_pitch_roll_deg"] = {ypr.x(), ypr.y(), ypr.z()};
    j["focal"] = r.pose.focal;
    j["intrinsics"] = {r.pose.K.fx, r.pose.K.fy, r.pose.K.cx, r.pose.K.cy};
    j["reprojection_px"] = {{"mean", r.pose.reprojection.mean}, {"median", r.pose.reprojection.median},
                            {"rms", r.pose.reprojection.rms}, {"max", r.pose.reprojection.max}};
  } else {
    j["reason"] = r.pose.reason;
  }
  j["focal_given"] = focal_given;
  j["inliers"] = r.pose.inlier_count();
  j["matches"] = r.matches_all.pixels.size();
  json tiles = json::array();
  for (const auto& t : r.tiles)
    tiles.push_back({{"tile", t.tile}, {"score", t.score}, {"groups", t.groups}, {"used", t.used}, {"inliers", t.inliers}});
  j["tiles"] = tiles;
  j["score"] = {{"total", r.score.total},
                {"similarity", r.score.similarity},
                {"frustum", r.score.frustum},
                {"groups_in_image", r.score.groups_in_image}};
  json hypotheses = json::array();
  for (const auto& h : r.hypotheses) {
    const Eigen::Vector3d ypr = yaw_pitch_roll_deg(h.pose.T_cam_world);
    hypotheses.push_back({{"source", h.source},
                          {"score", h.score.total},
                          {"inliers", h.pose.inlier_count()},
                          {"position", {h.pose.centre.x(), h.pose.centre.y(), h.pose.centre.z()}},
                          {"yaw_pitch_roll_deg", {ypr.x(), ypr.y(), ypr.z()}}});
  }
  j["hypotheses"] = hypotheses;
  j["times_ms"] = {{"image_encoder", r.times.image_encoder_ms}, {"tiles", r.times.tiles_ms},
                   {"pose", r.times.pose_ms}, {"total", r.times.total_ms}};
  return j;
}

}  // namespace trafficloc::cli
