// `trafficloc bench gemm`: fp32 GEMM on the chosen Vulkan device and on the CPU backend, side
// by side with a plain Eigen product of the same shape measured in the same run.

#include <Eigen/Core>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "args.hpp"
#include "backend_choice.hpp"
#include "bench_util.hpp"
#include "command.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::cli {
namespace {

struct Shape {
  int64_t M, N, K;
};

struct Result {
  double ms_timestamp = 0, ms_wall = 0;
};

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::vector<Shape> parse_shapes(const std::string& s) {
  std::vector<Shape> shapes;
  for (const std::string& item : list_value(s, "shapes")) {
    const auto d = dims_value(item, "shapes", 3, 1, 1 << 16, "MxNxK shapes, e.g. 1024x1024x1024");
    shapes.push_back({d[0], d[1], d[2]});
  }
  return shapes;
}

Result time_backend(Backend& be, const GemmDesc& d, const std::vector<float>& a, const std::vector<float>& b,
                    int runs, std::vector<float>* out, vk::Context* ctx) {
  auto A = be.allocate(a.size() * 4), B = be.allocate(b.size() * 4), C = be.allocate(size_t(d.M * d.N) * 4);
  be.upload(A, a.data(), a.size() * 4);
  be.upload(B, b.data(), b.size() * 4);
  be.gemm(d, A, B, C);  // warm-up: first dispatch pays the shader compile on lavapipe
  be.finish();
  std::vector<double> wall, stamps;
  for (int r = 0; r < runs; ++r) {
    if (ctx) ctx->profiler().reset();
    const double t0 = now_ms();
    be.gemm(d, A, B, C);
    be.finish();
    wall.push_back(now_ms() - t0);
    if (ctx && ctx->profiling()) stamps.push_back(ctx->profiler().total_us() * 1e-3);
  }
  if (out) {
    out->resize(size_t(d.M * d.N));
    be.download(C, out->data(), out->size() * 4);
  }
  Result res;
  res.ms_wall = median(wall);
  res.ms_timestamp = stamps.empty() ? res.ms_wall : median(stamps);
  return res;
}

// The CPU backend and a plain Eigen product of the same shape, timed alternately run by run so
// that both see the same machine state (turbo, caches, other processes).
struct CpuPair {
  double backend_ms, plain_ms;
};

CpuPair time_cpu_against_plain_eigen(cpu::CpuBackend& be, const GemmDesc& d, const std::vector<float>& a,
                                     const std::vector<float>& b, int runs, std::vector<float>& out) {
  auto A = be.allocate(a.size() * 4), B = be.allocate(b.size() * 4), C = be.allocate(size_t(d.M * d.N) * 4);
  be.upload(A, a.data(), a.size() * 4);
  be.upload(B, b.data(), b.size() * 4);
  Eigen::setNbThreads(be.threads());
  Eigen::Map<const RowMat> PA(a.data(), d.M, d.K), PB(b.data(), d.K, d.N);
  RowMat PC(d.M, d.N);
  be.gemm(d, A, B, C);  // warm-up both
  PC.noalias() = PA * PB;
  std::vector<double> tb, tp;
  for (int r = 0; r < runs; ++r) {
    double t0 = now_ms();
    be.gemm(d, A, B, C);
    tb.push_back(now_ms() - t0);
    t0 = now_ms();
    PC.noalias() = PA * PB;
    tp.push_back(now_ms() - t0);
  }
  out.resize(size_t(d.M * d.N));
  be.download(C, out.data(), out.size() * 4);
  return {median(tb), median(tp)};
}

int run_bench_gemm(const Args& args) {
  ArgParser parser(
      "Usage: trafficloc bench gemm [options]\n\n"
      "Times C = A*B (fp32, row-major) on the Vulkan device and on the CPU backend, next to a plain\n"
      "Eigen product of the same shape in the same run. Milliseconds are medians over --runs runs;\n"
      "Vulkan time is from GPU timestamps (wall time is printed next to it).",
      {device_option(),
       device_profile_option(),
       {"shapes", "comma-separated MxNxK list", true,
        "576x512x256,1024x1024x1024,20480x64x64,2048x256x1024,576x256x64"},
       integer_option("runs", "timed runs per shape and backend", "7", 1),
       choice_option("variant", "Vulkan GEMM variant: auto, texel or storage", "auto", {"auto", "texel", "storage"}),
       threads_option("CPU threads (0 = all)"),
       flag_option("json", "print JSON instead of a table"),
       {"profile", "write a Chrome trace of the Vulkan dispatches to this file and print the per-kernel table"}});
  if (!parser.parse(args)) return 0;
  const auto shapes = parse_shapes(parser.get("shapes"));
  const int runs = parser.get_int("runs");
  const std::string variant = parser.get("variant");
  check_output_file(parser.get("profile"), "profile", true);
  const bool json = parser.has("json");

  vk::ContextOptions vo;
  vo = vulkan_options(parser);
  vo.profiling = true;
  vk::VulkanBackend vkb(vo);
  if (variant == "texel") vkb.set_gemm_variant(vk::GemmVariant::Texel);
  if (variant == "storage") vkb.set_gemm_variant(vk::GemmVariant::Storage);
  cpu::CpuBackend cpub(parser.get_int("threads"));
  vk::Profiler all_events;

  nlohmann::json out = nlohmann::json::array();
  if (!json) {
    std::cout << "vulkan: " << vkb.context().device().name << " (gemm variant "
              << (vkb.gemm_variant() == vk::GemmVariant::Texel ? "texel" : "storage") << ")\n"
              << "cpu:    " << cpub.name() << "\n\n"
              << format("%-18s %10s %10s %9s %10s %9s %10s %9s %8s %9s %9s\n", "M,N,K", "vk ms", "vk wall", "vk GF/s",
                        "cpu ms", "cpu GF/s", "eigen ms", "eig GF/s", "vk/cpu", "cpu/eig", "max err");
  }
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  for (const Shape& s : shapes) {
    std::vector<float> a(size_t(s.M * s.K)), b(size_t(s.K * s.N));
    for (auto& x : a) x = U(rng);
    for (auto& x : b) x = U(rng);
    GemmDesc d;
    d.M = s.M;
    d.N = s.N;
    d.K = s.K;
    std::vector<float> c_vk, c_cpu;
    const Result rv = time_backend(vkb, d, a, b, runs, &c_vk, &vkb.context());
    for (const auto& e : vkb.context().profiler().events()) all_events.add(e);
    const CpuPair cp = time_cpu_against_plain_eigen(cpub, d, a, b, runs, c_cpu);
    Result rc;
    rc.ms_wall = rc.ms_timestamp = cp.backend_ms;
    const double re = cp.plain_ms;
    double err = 0, scale = 0;
    for (size_t i = 0; i < c_vk.size(); ++i) {
      err = std::max(err, double(std::fabs(c_vk[i] - c_cpu[i])));
      scale = std::max(scale, double(std::fabs(c_cpu[i])));
    }
    const double rel = scale > 0 ? err / scale : err;
    const double gf = d.flops() * 1e-6;  // GFLOP/s = flops / (ms * 1e6)
    const std::string shape = std::to_string(s.M) + "," + std::to_string(s.N) + "," + std::to_string(s.K);
    if (json) {
      out.push_back({{"shape", {s.M, s.N, s.K}}, {"backend", "vulkan"}, {"device", vkb.context().device().name},
                     {"ms", rv.ms_timestamp}, {"ms_wall", rv.ms_wall}, {"gflops", gf / rv.ms_timestamp},
                     {"max_rel_err_vs_cpu", rel}});
      out.push_back({{"shape", {s.M, s.N, s.K}}, {"backend", "cpu"}, {"device", cpub.name()}, {"ms", rc.ms_wall},
                     {"gflops", gf / rc.ms_wall}, {"ratio_vs_plain_eigen", re / rc.ms_wall}});
      out.push_back({{"shape", {s.M, s.N, s.K}}, {"backend", "eigen-plain"}, {"device", cpub.name()}, {"ms", re},
                     {"gflops", gf / re}});
    } else {
      std::cout << format("%-18s %10.3f %10.3f %9.1f %10.3f %9.1f %10.3f %9.1f %8.3f %9.3f %9.1e\n", shape.c_str(),
                          rv.ms_timestamp, rv.ms_wall, gf / rv.ms_timestamp, rc.ms_wall, gf / rc.ms_wall, re, gf / re,
                          rc.ms_wall / rv.ms_timestamp, re / rc.ms_wall, rel);
    }
  }
  if (json) std::cout << out.dump(2) << "\n";
  else
    std::cout << "\nvk/cpu = CPU time / Vulkan time (above 1: Vulkan faster); cpu/eig = plain Eigen time / CPU "
                 "backend time (target >= 0.9)\n";
  if (auto path = parser.value("profile")) {
    StagedOutputs outputs;
    all_events.write_chrome_trace(outputs.staged(*path));
    outputs.commit();
    (json ? std::cerr : std::cout) << "\n" << all_events.format_table() << "trace written to " << *path << "\n";
  }
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(bench_gemm, "bench gemm", "GEMM speed on Vulkan and the CPU backend", run_bench_gemm);

}  // namespace trafficloc::cli
