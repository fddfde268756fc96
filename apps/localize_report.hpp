#pragma once
// The human summary and the JSON of one localization (shared by localize and eval).
#include <nlohmann/json.hpp>
#include <string>

#include "trafficloc/localize/localizer.hpp"

namespace trafficloc::cli {

// Yaw (about z from +x, counter-clockwise), pitch (downwards) and roll of a camera, degrees.
Eigen::Vector3d yaw_pitch_roll_deg(const Pose& T_cam_world);
std::string localize_summary(const localize::Localization& r, bool focal_given);
nlohmann::json localize_json(const localize::Localization& r, bool focal_given, const std::string& model_path);

}  // namespace trafficloc::cli
