#include "localize_report.hpp"

#include <cmath>

#include "bench_util.hpp"

namespace trafficloc::cli {

Eigen::Vector3d yaw_pitch_roll_deg(const Pose& T) {
  const Eigen::Matrix3d R_world_cam = T.R.transpose();
  const Eigen::Vector3d fwd = R_world_cam.col(2), right = R_world_cam.col(0);
  const double deg = 180.0 / M_PI;
  return {std::atan2(fwd.y(), fwd.x()) * deg, std::asin(std::clamp(-fwd.z(), -1.0, 1.0)) * deg,
          std::asin(std::clamp(-right.z(), -1.0, 1.0)) * deg};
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
  j["times_ms"] = {{"image_encoder", r.times.image_encoder_ms}, {"tiles", r.times.tiles_ms},
                   {"pose", r.times.pose_ms}, {"total", r.times.total_ms}};
  return j;
}

}  // namespace trafficloc::cli
