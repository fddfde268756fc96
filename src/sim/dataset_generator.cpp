#include "trafficloc/sim/dataset_generator.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "trafficloc/core/error.hpp"
#include "trafficloc/geometry/point_cloud_io.hpp"
#include "trafficloc/geometry/voxel_downsample.hpp"
#include "trafficloc/io/image.hpp"
#include "trafficloc/sim/intersection_scene.hpp"
#include "trafficloc/sim/look.hpp"
#include "trafficloc/sim/random.hpp"
#include "trafficloc/sim/ray_caster.hpp"
#include "trafficloc/sim/renderer.hpp"

namespace trafficloc::sim {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<IntersectionSpec> make_intersections(const std::vector<int>& per_seen_style, std::uint64_t seed) {
  std::vector<IntersectionSpec> out;
  const auto& styles = world_styles();
  std::size_t seen = 0;
  for (std::size_t s = 0; s < styles.size(); ++s) {
    const int count = styles[s].seen ? (seen < per_seen_style.size() ? per_seen_style[seen] : 0) : 1;
    if (styles[s].seen) ++seen;
    for (int k = 0; k < count; ++k) {
      IntersectionSpec spec;
      char buf[16];
      std::snprintf(buf, sizeof buf, "_%02d", k + 1);
      spec.name = styles[s].name + buf;
      spec.style = styles[s].name;
      spec.seed = derive_seed(seed, {static_cast<std::uint64_t>(s), static_cast<std::uint64_t>(k)});
      if (!styles[s].seen) {
        spec.role = "test_unseen", spec.splits = {Split::test};
      } else if (k == 0) {
        spec.role = "test", spec.splits = {Split::test, Split::test_hard};
      } else {
        spec.role = "train", spec.splits = {Split::train};
      }
      out.push_back(spec);
    }
  }
  return out;
}

json split_json(const SplitProtocol& p) {
  return {{"grid", p.grid}, {"spacing", p.spacing}, {"heights", p.heights}, {"yaws", p.yaws},
          {"yaw_offset_deg", p.yaw_offset_deg}, {"pitches_deg", p.pitches_deg}};
}

std::uintmax_t folder_bytes(const fs::path& root) {
  std::uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) bytes += e.file_size();
  return bytes;
}

}  // namespace

GeneratorSettings preset_settings(const std::string& preset, std::uint64_t seed) {
  GeneratorSettings s;
  s.preset = preset;
  s.seed = seed;
  if (preset == "paper") {
    // 7 seen styles with 11, 11, 11, 11, 10, 10, 10 intersections (the first of each is the
    // test intersection) and one unseen-style test intersection: 67 train + 7 + 1 test.
    s.intersections = make_intersections({11, 11, 11, 11, 10, 10, 10}, seed);
  } else if (preset == "small") {
    s.protocol.train = {2, 10.0, {7.0}, 4, 0.0, {15.0, 30.0}};
    s.protocol.test = {1, 8.0, {6.5}, 4, 0.0, {15.0, 30.0}};
    s.protocol.test_hard = {1, 8.0, {6.5}, 4, 0.0, {20.0, 25.0}};
    s.drive_reach = 40.f;
    s.lidar.speed = 12.0;
    s.intersections = make_intersections({2}, seed);  // old_town_01 (test), old_town_02 (train)
    // plus the unseen style's test intersection, which make_intersections adds
  } else {
    TL_CHECK(false, "unknown preset '" << preset << "' (expected paper or small)");
  }
  return s;
}

std::string settings_json(const GeneratorSettings& s) {
  json j;
  j["preset"] = s.preset;
  j["seed"] = s.seed;
  j["generator_version"] = kGeneratorVersion;
  j["camera"] = {{"width", s.width}, {"height", s.height}, {"hfov_deg", s.hfov_deg}};
  j["protocol"] = {{"train", split_json(s.protocol.train)}, {"test", split_json(s.protocol.test)},
                   {"test_hard", split_json(s.protocol.test_hard)}};
  const auto& l = s.lidar;
  j["lidar"] = {{"rotation_hz", l.rotation_hz}, {"points_per_second", l.points_per_second}, {"channels", l.channels},
                {"upper_fov_deg", l.upper_fov_deg}, {"lower_fov_deg", l.lower_fov_deg}, {"range", l.range},
                {"range_noise", l.range_noise}, {"mount_height", l.mount_height}, {"speed", l.speed},
                {"drive_reach", s.drive_reach}};
  j["map"] = {{"crop_half_xy", s.crop_half_xy}, {"crop_z_min", s.crop_z_min}, {"crop_z_max", s.crop_z_max},
              {"voxel", s.voxel}};
  j["tiles"] = {{"size", s.tiling.size}, {"stride", s.tiling.stride}, {"min_points", s.tiling.min_points},
                {"min_fraction", s.association.min_fraction},
                {"max_points_per_tile", s.association.max_points_per_tile}};
  j["depth"] = s.depth;
  // Only a look other than the default is written, so that datasets made before looks existed
  // keep their settings (and can be resumed).
  if (s.look != "clear") j["look"] = s.look;
  json inter = json::array();
  for (const auto& i : s.intersections) {
    json splits = json::array();
    for (Split sp : i.splits) splits.push_back(split_name(sp));
    inter.push_back({{"name", i.name}, {"style", i.style}, {"role", i.role}, {"splits", splits}, {"seed", i.seed}});
  }
  j["intersections"] = inter;
  return j.dump();
}

std::size_t total_images(const GeneratorSettings& s) {
  std::size_t n = 0;
  for (const auto& i : s.intersections)
    for (Split sp : i.splits) n += s.protocol.of(sp).count();
  return n;
}

io::IntersectionRecord generate_intersection(const std::string& folder, const IntersectionSpec& spec,
                                             const GeneratorSettings& settings, IntersectionTiming* timing,
                                             const std::function<void()>& image_done) {
  using clock = std::chrono::steady_clock;
  const fs::path dir(folder);
  fs::create_directories(dir / "images");
  if (settings.depth) fs::create_directories(dir / "depth");
  const WorldStyle& style = world_style(spec.style);
  const IntersectionScene scene = build_intersection_scene(style, spec.seed);

  io::IntersectionRecord rec;
  rec.name = spec.name;
  rec.style = spec.style;
  rec.style_seen = style.seen;
  rec.role = spec.role;
  rec.seed = spec.seed;
  rec.voxel_size = settings.voxel;
  rec.crop_min = Eigen::Vector3f(-settings.crop_half_xy, -settings.crop_half_xy, settings.crop_z_min);
  rec.crop_max = Eigen::Vector3f(settings.crop_half_xy, settings.crop_half_xy, settings.crop_z_max);

  // The map: static world plus the parked vehicles that are gone when the images are taken.
  const auto t0 = clock::now();
  PointCloud map;
  {
    RayCaster map_world({&scene.static_world, &scene.map_only});
    LidarScanStats stats;
    const PointCloud raw = simulate_lidar_drive(map_world, drive_through_every_road(scene, settings.drive_reach),
                                                settings.lidar, Eigen::AlignedBox3f(rec.crop_min, rec.crop_max),
                                                derive_seed(spec.seed, {10}), settings.threads, &stats);
    TL_CHECK(!raw.empty(), spec.name << ": the LiDAR drive saw nothing inside the crop");
    map = voxel_downsample(raw, settings.voxel);  // PCL VoxelGrid
    rec.lidar_rays = stats.rays;
    rec.lidar_returns = stats.returns;
    rec.lidar_drive_m = stats.drive_length;
  }
  write_point_cloud((dir / rec.map).string(), map, /*binary=*/true);
  rec.map_points = map.size();
  const auto t1 = clock::now();

  // The images, one capture group (same moment, same traffic) at a time; the images of a group
  // are rendered in parallel, each on one thread, so the result does not depend on scheduling.
  const Intrinsics K = Intrinsics::from_hfov(settings.width, settings.height, settings.hfov_deg * M_PI / 180.0);
  const Look& look = look_named(settings.look);
  const Lighting lighting = lighting_for(look, scene.sun_direction);
  std::vector<Intrinsics> Ks;
  std::vector<Pose> poses;
  for (Split split : spec.splits) {
    const auto views = capture_views(settings.protocol.of(split), split, &scene);
    std::size_t begin = 0;
    while (begin < views.size()) {
      std::size_t end = begin;
      while (end < views.size() && views[end].capture_group == views[begin].capture_group) ++end;
      const std::uint64_t time_key = static_cast<std::uint64_t>(split) * 100000 + views[begin].capture_group;
      const TriangleMesh traffic = scene.dynamic_objects(time_key);
      RayCaster image_world({&scene.static_world, &traffic});
      std::vector<io::ImageRecord> records(end - begin);
      std::atomic<std::size_t> next{begin};
      std::mutex done_mutex;
      auto worker = [&] {
        for (std::size_t i = next++; i < end; i = next++) {
          const CameraView& v = views[i];
          RenderOptions opt;
          opt.threads = 1;
          RenderedView out = render_view(image_world, K, v.T_cam_world, lighting, opt);
          apply_camera_effects(out.image, look.camera,
                               derive_seed(spec.seed, {12, static_cast<std::uint64_t>(split), std::uint64_t(v.index)}));
          char name[64];
          std::snprintf(name, sizeof name, "%s_%04d.png", split_name(split), v.index);
          io::ImageRecord r;
          r.image = std::string("images/") + name;
          write_png((dir / r.image).string(), out.image);
          if (settings.depth) {
            r.depth = std::string("depth/") + name;
            write_depth_png((dir / r.depth).string(), out.depth);
          }
          r.split = split_name(split);
          r.index = v.index;
          r.capture_group = v.capture_group;
          r.K = K;
          r.T_cam_world = v.T_cam_world;
          r.position = v.position;
          r.height = v.height;
          r.yaw_deg = v.yaw_deg;
          r.pitch_deg = v.pitch_deg;
          records[i - begin] = r;
          if (image_done) {
            std::lock_guard<std::mutex> lock(done_mutex);
            image_done();
          }
        }
      };
      std::vector<std::thread> pool;
      for (int k = 1; k < std::max(1, settings.threads); ++k) pool.emplace_back(worker);
      worker();
      for (auto& t : pool) t.join();
      for (auto& r : records) {
        Ks.push_back(r.K);
        poses.push_back(r.T_cam_world);
        rec.images.push_back(std::move(r));
      }
      begin = end;
    }
  }
  const auto t2 = clock::now();

  // Tiles and the images associated with each.
  const auto tiles = make_tiles(map, settings.tiling);
  const auto links = associate_tiles_with_images(map, tiles, Ks, poses, settings.association);
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    io::TileRecord tr;
    tr.index = int(t);
    tr.min_corner = tiles[t].min_corner;
    tr.size = tiles[t].size;
    tr.points = tiles[t].indices.size();
    for (const auto& l : links[t]) tr.images.push_back(l.image), tr.fractions.push_back(l.fraction);
    rec.tiles.push_back(tr);
  }
  io::write_intersection_record((dir / "intersection.json").string(), rec);
  if (timing) {
    timing->lidar_seconds = std::chrono::duration<double>(t1 - t0).count();
    timing->render_seconds = std::chrono::duration<double>(t2 - t1).count();
    timing->lidar_rays = rec.lidar_rays;
  }
  return rec;
}

GenerationReport generate_dataset(const std::string& root_str, const GeneratorSettings& settings,
                                  const GenerateOptions& options) {
  using clock = std::chrono::steady_clock;
  TL_CHECK(!settings.intersections.empty(), "the generator settings list no intersection");
  TL_CHECK(settings.width > 0 && settings.height > 0 && settings.hfov_deg > 0 && settings.hfov_deg < 180,
           "invalid camera " << settings.width << "x" << settings.height << ", hfov " << settings.hfov_deg);
  TL_CHECK(!(options.overwrite && options.resume), "choose either overwrite or resume, not both");
  for (const auto& name : options.only) {
    bool known = false;
    for (const auto& spec : settings.intersections) known = known || spec.name == name;
    TL_CHECK(known, "preset " << settings.preset << " has no intersection named '" << name << "'");
  }
  const fs::path root(root_str);
  look_named(settings.look);  // an unknown look fails before anything is written
  const std::string settings_text = settings_json(settings);
  const fs::path index_path = root / "dataset.json";
  const bool exists_non_empty = fs::exists(root) && !fs::is_empty(root);
  if (exists_non_empty) {
    if (options.overwrite) {
      TL_CHECK(fs::exists(index_path) || fs::is_empty(root),
               root_str << " is not a trafficloc dataset (no dataset.json); refusing to delete it");
      fs::remove_all(root);
    } else if (options.resume) {
      TL_CHECK(fs::exists(index_path), root_str << " exists but has no dataset.json; cannot resume");
      const io::DatasetIndex old = io::read_dataset_index(index_path.string());
      TL_CHECK(json::parse(old.settings_json) == json::parse(settings_text),
               root_str << " was generated with other settings; cannot resume (use --overwrite)");
    } else {
      TL_CHECK(false, root_str << " already exists; pass --resume to continue it or --overwrite to replace it");
    }
  }
  fs::create_directories(root);

  io::DatasetIndex index;
  index.generator_version = kGeneratorVersion;
  index.preset = settings.preset;
  index.seed = settings.seed;
  for (const auto& s : world_styles()) index.styles.emplace_back(s.name, s.seen);
  std::vector<std::string> seen_tests;
  for (const auto& spec : settings.intersections) {
    io::DatasetEntry e;
    e.name = spec.name, e.style = spec.style, e.role = spec.role;
    for (Split sp : spec.splits) e.splits.push_back(split_name(sp)), e.images += settings.protocol.of(sp).count();
    index.intersections.push_back(e);
    if (spec.role == "train") index.splits["train"].push_back(spec.name);
    if (spec.role == "test") index.splits["T1-T7"].push_back(spec.name), index.splits["T1-T7_hard"].push_back(spec.name);
    if (spec.role == "test_unseen") index.splits["T10"].push_back(spec.name);
  }
  index.settings_json = settings_text;
  io::write_dataset_index(index_path.string(), index);

  GenerationReport report;
  GenerationProgress progress;
  progress.intersections_total = 0;
  for (const auto& spec : settings.intersections) {
    if (!options.only.empty() && std::find(options.only.begin(), options.only.end(), spec.name) == options.only.end())
      continue;
    ++progress.intersections_total;
    for (Split sp : spec.splits) progress.images_total += settings.protocol.of(sp).count();
  }
  const auto start = clock::now();
  std::size_t generated_images = 0;
  auto report_progress = [&] {
    progress.elapsed_s = std::chrono::duration<double>(clock::now() - start).count();
    progress.images_per_s = progress.elapsed_s > 0 ? generated_images / progress.elapsed_s : 0;
    const std::size_t left = progress.images_total - progress.images_done;
    progress.eta_s = progress.images_per_s > 0 ? left / progress.images_per_s : 0;
    if (options.progress) options.progress(progress);
  };
  for (const auto& spec : settings.intersections) {
    if (!options.only.empty() && std::find(options.only.begin(), options.only.end(), spec.name) == options.only.end())
      continue;
    const fs::path dir = root / spec.name;
    std::size_t images = 0;
    for (Split sp : spec.splits) images += settings.protocol.of(sp).count();
    if (fs::exists(dir / "intersection.json")) {
      try {
        const auto rec = io::read_intersection_record((dir / "intersection.json").string());
        if (rec.images.size() == images) {
          ++report.skipped;
          ++progress.intersections_done;
          progress.images_done += images;
          continue;
        }
      } catch (const Error&) {
        // unreadable: generate it again
      }
    }
    if (options.max_intersections >= 0 && report.generated >= options.max_intersections) break;
    if (fs::exists(dir)) fs::remove_all(dir);  // a half-written intersection from an interrupted run
    progress.current = spec.name;
    IntersectionTiming timing;
    io::IntersectionRecord rec;
    try {
      rec = generate_intersection(dir.string(), spec, settings, &timing, [&] {
        ++progress.images_done;
        ++generated_images;
        report_progress();
      });
    } catch (...) {
      std::error_code ec;
      fs::remove_all(dir, ec);  // no half-written intersection
      throw;
    }
    ++report.generated;
    ++progress.intersections_done;
    report.images += rec.images.size();
    report.lidar_rays += timing.lidar_rays;
    report.map_points += rec.map_points;
    report.lidar_seconds += timing.lidar_seconds;
    report.render_seconds += timing.render_seconds;
    report_progress();
  }
  report.seconds = std::chrono::duration<double>(clock::now() - start).count();
  report.bytes = folder_bytes(root);
  return report;
}

}  // namespace trafficloc::sim
