#pragma once
// World styles: the eight kinds of towns the synthetic intersections are drawn from. Seven are
// "seen" (train and test intersections), one is kept "unseen" for the T10 split. They differ the
// way the towns of a driving simulator do: road widths and lane counts, sidewalks, buildings,
// vegetation, materials and colours.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace trafficloc::sim {

enum class BuildingKind { tower, midrise, shop_row, house, farm };

struct WorldStyle {
  std::string name;
  bool seen = true;  // false: the unseen style of the T10 split

  // Roads
  int lanes_main_min = 1, lanes_main_max = 1;  // per direction, main road
  int lanes_side_min = 1, lanes_side_max = 1;  // per direction, crossing road
  float lane_width = 3.5f;
  float median_width = 0.f;        // raised median on the main road, 0 = none
  bool parking_lane = false;       // a parking strip along the curb
  bool yellow_centre_line = false; // double solid yellow; otherwise dashed white
  bool crosswalks = true;
  bool lane_markings = true;
  float skew_max_deg = 10.f;       // random deviation of each arm from a right angle
  float t_junction_prob = 0.3f;
  float plaza_prob = 0.f;          // roundabout-like plaza with a central island
  float corner_radius_min = 4.f, corner_radius_max = 8.f;

  // Roadside
  float sidewalk_width = 3.f;  // 0 = none (rural shoulder instead)
  float curb_height = 0.15f;

  // Buildings
  BuildingKind buildings = BuildingKind::midrise;
  float building_height_min = 8.f, building_height_max = 20.f;
  float frontage_min = 10.f, frontage_max = 25.f;  // width along the street
  float depth_min = 10.f, depth_max = 20.f;
  float setback_min = 0.f, setback_max = 1.f;      // from the sidewalk's outer edge
  float building_gap_max = 4.f;
  float building_fill = 0.9f;  // probability that a frontage slot holds a building
  bool glass_facades = false;
  std::vector<Eigen::Vector3f> wall_colours;
  std::vector<Eigen::Vector3f> roof_colours;

  // Vegetation and furniture
  float tree_spacing = 12.f;  // along sidewalks / roadsides, 0 = none
  float lot_tree_density = 0.f;  // trees per 100 m^2 of open lot
  float bush_density = 0.f;
  float lamp_spacing = 25.f;
  bool traffic_lights = true;  // otherwise stop signs
  float fence_prob = 0.f;
  float bus_stop_prob = 0.3f;

  // Ground colours (linear albedo)
  Eigen::Vector3f asphalt = {0.09f, 0.09f, 0.095f};
  Eigen::Vector3f sidewalk = {0.42f, 0.41f, 0.39f};
  Eigen::Vector3f lot = {0.16f, 0.26f, 0.08f};  // grass
  bool lot_is_field = false;  // fields with crop rows (rural)
  bool lot_is_paved = false;  // plazas, urban courtyards

  // Traffic
  float parked_per_100m = 6.f;  // parked vehicles per 100 m of curb (if parking lane)
  int moving_vehicles = 8;
  int pedestrians = 10;
};

// The eight styles, the seen ones first; the last one is the unseen style.
const std::vector<WorldStyle>& world_styles();
const WorldStyle& world_style(const std::string& name);  // throws trafficloc::Error if unknown

}  // namespace trafficloc::sim
