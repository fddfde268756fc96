// `trafficloc bench startup`: the time from process start to the first pose, as a cabinet sees
// it: trafficloc-localize (the edge program over the runtime library) started as a new process
// on a prepared map of the bench scene, each run timed from the spawn to its exit. The CPU
// backend, and the Vulkan device with a cold shader cache (fresh Mesa and pipeline caches) and a
// warm one. Then, in this process, the first dispatch of every kernel timed alone on a cold
// cache and again on a second device of the same process: the difference is what compiling
// that kernel costs at start-up (lavapipe compiles at the first dispatch; on GPUs the pipeline
// cache holds the compiled code). A new process warms more slowly than the second device of
// one process: Mesa's cache fills over several processes (the table of runs shows it).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "args.hpp"
#include "backend_choice.hpp"
#include "bench_scene.hpp"
#include "bench_util.hpp"
#include "command.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/localize/map_file.hpp"
#include "trafficloc/model/model_loading.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

extern char** environ;

namespace trafficloc::cli {
namespace {

namespace fs = std::filesystem;

constexpr double kTargetCpuStartupMs = 1000;

// Runs argv with the environment plus `env` (NAME=value), output discarded; returns the wall
// time in ms from the spawn to the exit. Throws when it cannot start or fails (exit 3, a failed
// verdict, is a pose too).
double run_process(const std::vector<std::string>& argv, const std::vector<std::string>& env) {
  std::vector<std::string> envs;
  for (char** e = environ; *e; ++e) {
    const std::string var = *e;
    const bool overridden = std::any_of(env.begin(), env.end(), [&](const std::string& o) {
      return var.compare(0, o.find('=') + 1, o, 0, o.find('=') + 1) == 0;
    });
    if (!overridden) envs.push_back(var);
  }
  envs.insert(envs.end(), env.begin(), env.end());
  std::vector<char*> args, envp;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  for (const std::string& e : envs) envp.push_back(const_cast<char*>(e.c_str()));
  args.push_back(nullptr);
  envp.push_back(nullptr);
  posix_spawn_file_actions_t io;
  posix_spawn_file_actions_init(&io);
  posix_spawn_file_actions_addopen(&io, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&io, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const double t0 = now_ms();
  const int rc = posix_spawn(&pid, args[0], &io, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&io);
  TL_CHECK(rc == 0, "bench startup: cannot start " << argv[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  const double ms = now_ms() - t0;
  TL_CHECK(WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 3),
           "bench startup: " << argv[0] << " failed (status " << status << "); run it by hand to see why");
  return ms;
}

struct Startup {
  std::string mode;
  double first_ms = 0, median_ms = 0;  // the first run, and the median of the later ones
};

// Per kernel: its first dispatch's host time on a cold and on a warm shader cache.
struct KernelCompile {
  double cold_ms = 0, warm_ms = 0;
};

std::map<std::string, KernelCompile> first_dispatch_costs(const ArgParser& p, const std::string& model_path,
                                                         const localize::PreparedMap& map, const BenchScene& sc,
                                                         const fs::path& cache) {
  std::map<std::string, KernelCompile> out;
  // Mesa reads its cache folder when a device is created: one fresh folder, used cold then warm.
  setenv("MESA_SHADER_CACHE_DIR", (cache / "mesa-in-process").c_str(), 1);
  for (const bool warm : {false, true}) {
    vk::ContextOptions o = vulkan_options(p);
    o.time_first_dispatches = true;
    o.pipeline_cache_dir = (cache / "pipelines-in-process").string();
    vk::VulkanBackend be(o);
    const auto net = model::load_model(be, model_path);
    localize::localize(*net, sc.image, sc.K, map);
    for (const vk::FirstDispatch& d : be.context().first_dispatches())
      (warm ? out[d.kernel].warm_ms : out[d.kernel].cold_ms) += d.ms;
  }
  unsetenv("MESA_SHADER_CACHE_DIR");
  return out;
}

int run_bench_startup(const Args& args) {
  ArgParser p("trafficloc bench startup [--backend cpu|vulkan|both] [--runs N] [--json]\n"
              "Time from process start to the first pose: trafficloc-localize on a prepared map of a generated\n"
              "intersection, a new process per run (CPU backend; Vulkan with a cold and a warm shader cache), and\n"
              "the first-dispatch (compile) cost of every kernel, cold against warm. Target: CPU under 1 s.",
              {choice_option("backend", "cpu, vulkan or both", "both", {"cpu", "vulkan", "both"}),
               device_option(), device_profile_option(), threads_option(),
               {"model", "model file (default: the shipped models/trafficloc_edge.model)", true, ""},
               integer_option("runs", "runs per mode after the first (median reported)", "3", 1),
               flag_option("json", "print JSON instead of tables")});
  if (!p.parse(args)) return 0;
  const int runs = p.get_int("runs");
  const std::string model_path = p.get("model").empty() ? model::default_model_path() : p.get("model");
  std::error_code ec;
  const fs::path edge = fs::read_symlink("/proc/self/exe", ec).parent_path() / "trafficloc-localize";
  TL_CHECK(!ec && fs::exists(edge), "bench startup: " << edge.string()
                                                      << " not found (build the trafficloc_localize_edge target)");

  const TempFolder tmp("trafficloc_bench_startup");
  if (!p.has("json")) std::fprintf(stderr, "bench startup: generating the intersection...\n");
  const BenchScene sc = make_bench_scene(tmp.path / "scene", p.get_int("threads"));
  const fs::path image = tmp.path / "camera.png", site = tmp.path / "site.tlmap";
  write_png(image.string(), sc.image);
  cpu::CpuBackend cpu(1);
  const auto net = model::load_model(cpu, model_path);
  const localize::PreparedMap map = localize::prepare_map(net->config, sc.map);
  localize::write_prepared_map(site.string(), map, net->config, {}, "bench scene");

  const std::string intrinsics = format("%.6f,%.6f,%.6f,%.6f", sc.K.fx, sc.K.fy, sc.K.cx, sc.K.cy);
  auto command = [&](const std::string& backend) {
    std::vector<std::string> argv = {edge.string(), "--map", site.string(), "--image", image.string(),
                                     "--intrinsics", intrinsics, "--model", model_path, "--backend", backend,
                                     "--threads", std::to_string(p.get_int("threads"))};
    if (backend == "vulkan" && p.has("device")) argv.insert(argv.end(), {"--device", p.get("device")});
    if (backend == "vulkan" && p.has("device-profile")) argv.insert(argv.end(), {"--device-profile", p.get("device-profile")});
    return argv;
  };
  auto time_mode = [&](const std::string& mode, const std::vector<std::string>& argv, const std::vector<std::string>& env) {
    Startup s{mode};
    s.first_ms = run_process(argv, env);
    std::vector<double> later;
    for (int r = 0; r < runs; ++r) later.push_back(run_process(argv, env));
    s.median_ms = median(later);
    return s;
  };
  std::vector<Startup> modes;
  const bool want_cpu = p.get("backend") != "vulkan", want_vulkan = p.get("backend") != "cpu";
  if (want_cpu) modes.push_back(time_mode("cpu", command("cpu"), {}));
  std::map<std::string, KernelCompile> kernels;
  std::vector<double> warm_runs;
  if (want_vulkan) {
    // Cold: empty Mesa shader cache and pipeline cache; the later runs find them filled.
    const fs::path cache = tmp.path / "caches";
    const std::vector<std::string> env = {"MESA_SHADER_CACHE_DIR=" + (cache / "mesa").string(),
                                          "XDG_CACHE_HOME=" + (cache / "xdg").string()};
    // Mesa's cache fills over several processes (lavapipe: 17 s, 8 s, 4.8 s, then 2.9 s here), so
    // "warm" is the first run within 10 % of the one before it (at most 8 runs).
    const double cold = run_process(command("vulkan"), env);
    std::vector<double> warm = {run_process(command("vulkan"), env)};
    while (warm.size() < 8 && (warm.size() < 2 || std::abs(warm.back() - warm[warm.size() - 2]) > 0.1 * warm.back()))
      warm.push_back(run_process(command("vulkan"), env));
    modes.push_back({"vulkan, cold shader cache", cold, cold});
    modes.push_back({format("vulkan, warm shader cache (run %zu)", warm.size() + 1), warm.back(), warm.back()});
    warm_runs = warm;
    kernels = first_dispatch_costs(p, model_path, map, sc, cache);
  }

  double compile_cold = 0, compile_warm = 0;
  for (const auto& [name, k] : kernels) compile_cold += k.cold_ms, compile_warm += k.warm_ms;
  if (p.has("json")) {
    nlohmann::json out;
    out["model"] = model_path;
    out["runs"] = runs;
    for (const Startup& s : modes) out["startup_ms"][s.mode] = {{"first", s.first_ms}, {"median", s.median_ms}};
    if (want_vulkan) out["vulkan_runs_after_cold_ms"] = warm_runs;
    for (const auto& [name, k] : kernels) out["first_dispatch_ms"][name] = {{"cold", k.cold_ms}, {"warm", k.warm_ms}};
    if (want_cpu) out["targets"] = {{"cpu_startup_ms", kTargetCpuStartupMs}, {"met", modes.front().median_ms < kTargetCpuStartupMs}};
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("process start to first pose (trafficloc-localize, %zu tiles of a prepared map, %s threads)\n\n",
              map.tiles.size(), p.get("threads").c_str());
  std::printf("| mode | first run (ms) | median of the next %d (ms) |\n|---|---:|---:|\n", runs);
  for (const Startup& s : modes)
    std::printf("| %s | %.0f | %s |\n", s.mode.c_str(), s.first_ms,
                s.mode.rfind("vulkan", 0) == 0 ? "-" : format("%.0f", s.median_ms).c_str());
  if (want_vulkan) {
    std::printf("\nVulkan runs after the cold one (ms):");
    for (double ms : warm_runs) std::printf(" %.0f", ms);
    std::printf("\n");
  }
  if (!kernels.empty()) {
    std::vector<std::pair<std::string, KernelCompile>> sorted(kernels.begin(), kernels.end());
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
      return a.second.cold_ms - a.second.warm_ms > b.second.cold_ms - b.second.warm_ms;
    });
    std::printf("\nfirst dispatch of each kernel, alone (ms): cold cache, warm cache, compile = cold - warm; %zu "
                "kernels, %.0f ms cold, %.0f ms warm\n\n| kernel | cold | warm | compile |\n|---|---:|---:|---:|\n",
                sorted.size(), compile_cold, compile_warm);
    for (std::size_t i = 0; i < sorted.size() && i < 15; ++i)
      std::printf("| %s | %.1f | %.1f | %.1f |\n", sorted[i].first.c_str(), sorted[i].second.cold_ms,
                  sorted[i].second.warm_ms, sorted[i].second.cold_ms - sorted[i].second.warm_ms);
    if (sorted.size() > 15) std::printf("| (%zu more) | | | |\n", sorted.size() - 15);
  }
  if (want_cpu)
    std::printf("\ntarget: CPU start-up %.0f ms %s 1000 ms (%s)\n", modes.front().median_ms,
                modes.front().median_ms < kTargetCpuStartupMs ? "<" : ">=",
                modes.front().median_ms < kTargetCpuStartupMs ? "met" : "missed");
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(bench_startup, "bench startup",
                   "process start to first pose (CPU; Vulkan cold and warm cache), compile cost per kernel",
                   run_bench_startup);

}  // namespace trafficloc::cli
