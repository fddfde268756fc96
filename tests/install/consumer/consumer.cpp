// A program outside the tree, built against an installed trafficloc: the shipped model (found
// beside the installed library), a prepared map and one image in, the pose out.
//   consumer SITE.tlmap IMAGE.png HFOV_DEG
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include <trafficloc/runtime.hpp>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: consumer SITE.tlmap IMAGE.png HFOV_DEG\n");
    return 2;
  }
  try {
    trafficloc::cpu::CpuBackend backend(1);
    const auto net = trafficloc::model::load_model(backend, trafficloc::model::default_model_path());
    const trafficloc::localize::PreparedMap map = trafficloc::localize::read_prepared_map(argv[1], net->config);
    const trafficloc::RgbImage image = trafficloc::read_png(argv[2]);
    const double hfov = std::atof(argv[3]) * M_PI / 180;
    const auto K = trafficloc::Intrinsics::from_hfov(image.width, image.height, hfov);
    const trafficloc::localize::Localization r = trafficloc::localize::localize(*net, image, K, map);
    const Eigen::Vector3d c = r.pose.T_cam_world.centre();
    std::printf("trafficloc %s: %zu tiles, verdict %s, camera at (%.2f, %.2f, %.2f), %zu inliers\n",
                trafficloc::runtime_version(), map.tiles.size(), r.verdict.c_str(), c.x(), c.y(), c.z(),
                r.pose.inlier_count());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
