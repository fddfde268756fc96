#include "trafficloc/sim/world_style.hpp"

#include "trafficloc/core/error.hpp"

namespace trafficloc::sim {
namespace {

using C = Eigen::Vector3f;

std::vector<WorldStyle> make_styles() {
  std::vector<WorldStyle> s;
  {  // Small old town: two-lane streets, brick terraces of 2-4 floors, street trees.
    WorldStyle w;
    w.name = "old_town";
    w.buildings = BuildingKind::shop_row;
    w.building_height_min = 7, w.building_height_max = 14;
    w.frontage_min = 7, w.frontage_max = 14, w.depth_min = 10, w.depth_max = 16;
    w.building_gap_max = 1.0f, w.building_fill = 0.95f;
    w.wall_colours = {C(0.35f, 0.14f, 0.09f), C(0.42f, 0.2f, 0.12f), C(0.55f, 0.45f, 0.32f),
                      C(0.3f, 0.12f, 0.08f), C(0.6f, 0.55f, 0.45f)};
    w.roof_colours = {C(0.12f, 0.1f, 0.09f), C(0.3f, 0.12f, 0.08f)};
    w.sidewalk_width = 3.f, w.tree_spacing = 14.f, w.lamp_spacing = 20.f;
    w.traffic_lights = false, w.parking_lane = true, w.parked_per_100m = 7.f;
    w.skew_max_deg = 8.f, w.t_junction_prob = 0.35f;
    w.moving_vehicles = 5, w.pedestrians = 10;
    s.push_back(w);
  }
  {  // Village: narrow streets, detached houses with gable roofs, hedges and lawns.
    WorldStyle w;
    w.name = "village";
    w.lane_width = 3.0f;
    w.buildings = BuildingKind::house;
    w.building_height_min = 3, w.building_height_max = 6.5f;
    w.frontage_min = 8, w.frontage_max = 12, w.depth_min = 8, w.depth_max = 11;
    w.setback_min = 3, w.setback_max = 7, w.building_gap_max = 8, w.building_fill = 0.85f;
    w.wall_colours = {C(0.7f, 0.66f, 0.55f), C(0.62f, 0.5f, 0.38f), C(0.75f, 0.72f, 0.68f),
                      C(0.5f, 0.55f, 0.6f)};
    w.roof_colours = {C(0.35f, 0.1f, 0.06f), C(0.18f, 0.18f, 0.2f), C(0.4f, 0.22f, 0.1f)};
    w.sidewalk_width = 2.f, w.tree_spacing = 16.f, w.lamp_spacing = 30.f, w.bush_density = 0.5f;
    w.lot_tree_density = 0.08f, w.fence_prob = 0.6f, w.traffic_lights = false;
    w.yellow_centre_line = false, w.bus_stop_prob = 0.15f;
    w.skew_max_deg = 15.f, w.t_junction_prob = 0.5f;
    w.moving_vehicles = 3, w.pedestrians = 5;
    s.push_back(w);
  }
  {  // City: two lanes each way, mid-rise blocks, traffic lights, double yellow lines.
    WorldStyle w;
    w.name = "city";
    w.lanes_main_min = 2, w.lanes_main_max = 2, w.lanes_side_min = 1, w.lanes_side_max = 2;
    w.buildings = BuildingKind::midrise;
    w.building_height_min = 12, w.building_height_max = 32;
    w.frontage_min = 14, w.frontage_max = 28, w.depth_min = 14, w.depth_max = 24;
    w.building_gap_max = 3.f;
    w.wall_colours = {C(0.55f, 0.52f, 0.47f), C(0.4f, 0.38f, 0.36f), C(0.6f, 0.5f, 0.4f),
                      C(0.3f, 0.32f, 0.35f), C(0.65f, 0.62f, 0.58f)};
    w.roof_colours = {C(0.25f, 0.25f, 0.25f)};
    w.sidewalk_width = 4.f, w.tree_spacing = 18.f, w.lamp_spacing = 22.f;
    w.yellow_centre_line = true, w.bus_stop_prob = 0.4f;
    w.asphalt = C(0.07f, 0.07f, 0.075f);
    w.moving_vehicles = 12, w.pedestrians = 16;
    s.push_back(w);
  }
  {  // Boulevard: wide roads with a planted median, sparse commercial buildings, many trees.
    WorldStyle w;
    w.name = "boulevard";
    w.lanes_main_min = 2, w.lanes_main_max = 3, w.lanes_side_min = 1, w.lanes_side_max = 2;
    w.median_width = 3.f;
    w.buildings = BuildingKind::midrise;
    w.building_height_min = 6, w.building_height_max = 14;
    w.frontage_min = 18, w.frontage_max = 35, w.depth_min = 15, w.depth_max = 25;
    w.setback_min = 4, w.setback_max = 12, w.building_gap_max = 15, w.building_fill = 0.6f;
    w.wall_colours = {C(0.7f, 0.68f, 0.62f), C(0.45f, 0.5f, 0.55f), C(0.6f, 0.58f, 0.5f)};
    w.roof_colours = {C(0.3f, 0.3f, 0.3f)};
    w.sidewalk_width = 3.f, w.tree_spacing = 10.f, w.lamp_spacing = 30.f;
    w.lot_tree_density = 0.15f, w.bush_density = 0.4f;
    w.skew_max_deg = 5.f, w.t_junction_prob = 0.25f;
    w.asphalt = C(0.11f, 0.11f, 0.11f);
    w.moving_vehicles = 10, w.pedestrians = 6;
    s.push_back(w);
  }
  {  // Business district: glass office buildings, wide sidewalks, paved courtyards.
    WorldStyle w;
    w.name = "business";
    w.lanes_main_min = 2, w.lanes_main_max = 3, w.lanes_side_min = 2, w.lanes_side_max = 2;
    w.buildings = BuildingKind::tower;
    w.building_height_min = 20, w.building_height_max = 45;
    w.frontage_min = 18, w.frontage_max = 30, w.depth_min = 18, w.depth_max = 28;
    w.setback_min = 1, w.setback_max = 5, w.building_gap_max = 8;
    w.glass_facades = true;
    w.wall_colours = {C(0.2f, 0.28f, 0.32f), C(0.3f, 0.33f, 0.3f), C(0.15f, 0.2f, 0.28f),
                      C(0.5f, 0.5f, 0.5f)};
    w.roof_colours = {C(0.35f, 0.35f, 0.35f)};
    w.sidewalk_width = 5.f, w.tree_spacing = 15.f, w.lamp_spacing = 25.f;
    w.lot_is_paved = true, w.plaza_prob = 0.2f;
    w.sidewalk = C(0.5f, 0.48f, 0.45f);
    w.moving_vehicles = 14, w.pedestrians = 20;
    s.push_back(w);
  }
  {  // Suburb: long wide two-lane roads, houses behind fences and lawns.
    WorldStyle w;
    w.name = "suburb";
    w.lane_width = 3.8f;
    w.buildings = BuildingKind::house;
    w.building_height_min = 3.5f, w.building_height_max = 7;
    w.frontage_min = 10, w.frontage_max = 16, w.depth_min = 9, w.depth_max = 13;
    w.setback_min = 6, w.setback_max = 10, w.building_gap_max = 10, w.building_fill = 0.8f;
    w.wall_colours = {C(0.8f, 0.78f, 0.72f), C(0.55f, 0.6f, 0.65f), C(0.75f, 0.65f, 0.5f),
                      C(0.6f, 0.7f, 0.6f)};
    w.roof_colours = {C(0.2f, 0.2f, 0.22f), C(0.3f, 0.25f, 0.2f)};
    w.sidewalk_width = 1.8f, w.tree_spacing = 20.f, w.lamp_spacing = 35.f;
    w.lot_tree_density = 0.1f, w.bush_density = 0.6f, w.fence_prob = 0.8f;
    w.skew_max_deg = 6.f, w.t_junction_prob = 0.4f, w.corner_radius_min = 6, w.corner_radius_max = 10;
    w.lot = C(0.2f, 0.3f, 0.1f);
    w.moving_vehicles = 4, w.pedestrians = 4;
    s.push_back(w);
  }
  {  // Countryside: narrow roads without sidewalks, fields, barns and tree lines.
    WorldStyle w;
    w.name = "countryside";
    w.lane_width = 3.0f;
    w.crosswalks = false;
    w.buildings = BuildingKind::farm;
    w.building_height_min = 4, w.building_height_max = 8;
    w.frontage_min = 10, w.frontage_max = 20, w.depth_min = 8, w.depth_max = 14;
    w.setback_min = 8, w.setback_max = 25, w.building_gap_max = 40, w.building_fill = 0.35f;
    w.wall_colours = {C(0.45f, 0.1f, 0.07f), C(0.65f, 0.6f, 0.5f), C(0.4f, 0.3f, 0.2f)};
    w.roof_colours = {C(0.25f, 0.25f, 0.27f), C(0.35f, 0.15f, 0.08f)};
    w.sidewalk_width = 0.f, w.curb_height = 0.05f, w.tree_spacing = 9.f, w.lamp_spacing = 0.f;
    w.lot_tree_density = 0.03f, w.bush_density = 0.2f, w.fence_prob = 0.7f;
    w.traffic_lights = false, w.bus_stop_prob = 0.1f;
    w.skew_max_deg = 20.f, w.t_junction_prob = 0.5f;
    w.lot_is_field = true, w.lot = C(0.3f, 0.27f, 0.1f);
    w.asphalt = C(0.13f, 0.13f, 0.12f);
    w.moving_vehicles = 2, w.pedestrians = 1;
    s.push_back(w);
  }
  {  // Downtown (unseen style): towers, a plaza, stone paving, colourful facades.
    WorldStyle w;
    w.name = "downtown";
    w.seen = false;
    w.lanes_main_min = 2, w.lanes_main_max = 2, w.lanes_side_min = 1, w.lanes_side_max = 2;
    w.parking_lane = true, w.parked_per_100m = 5.f;
    w.buildings = BuildingKind::tower;
    w.building_height_min = 15, w.building_height_max = 60;
    w.frontage_min = 15, w.frontage_max = 26, w.depth_min = 15, w.depth_max = 25;
    w.building_gap_max = 2;
    w.wall_colours = {C(0.6f, 0.35f, 0.2f), C(0.7f, 0.7f, 0.72f), C(0.25f, 0.3f, 0.45f),
                      C(0.55f, 0.5f, 0.3f), C(0.4f, 0.2f, 0.2f)};
    w.roof_colours = {C(0.3f, 0.3f, 0.32f)};
    w.sidewalk_width = 5.f, w.tree_spacing = 12.f, w.lamp_spacing = 18.f;
    w.lot_is_paved = true, w.plaza_prob = 0.5f, w.yellow_centre_line = true;
    w.sidewalk = C(0.38f, 0.33f, 0.3f);
    w.moving_vehicles = 14, w.pedestrians = 24;
    s.push_back(w);
  }
  return s;
}

}  // namespace

const std::vector<WorldStyle>& world_styles() {
  static const std::vector<WorldStyle> styles = make_styles();
  return styles;
}

const WorldStyle& world_style(const std::string& name) {
  for (const auto& s : world_styles())
    if (s.name == name) return s;
  TL_CHECK(false, "unknown world style '" << name << "'");
  return world_styles().front();
}

}  // namespace trafficloc::sim
