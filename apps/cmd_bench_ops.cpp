// `trafficloc bench ops`: the network's heavy ops on the Vulkan device and on the CPU backend,
// side by side in one run: fused attention (forward, backward), one fusion block (forward,
// forward + backward), conv2d and depthwise conv2d (forward, backward), and cosine similarity +
// window soft-argmax; with --load, again beside a busy process.
#include <cmath>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "args.hpp"
#include "backend_choice.hpp"
#include "bench_util.hpp"
#include "busy_neighbour.hpp"
#include "command.hpp"
#include "trafficloc/cpu/cpu_backend.hpp"
#include "trafficloc/nn/layers.hpp"
#include "trafficloc/tensor/ops.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::cli {
namespace {

using namespace tensor;

Tensor random_tensor(Backend& be, Shape shape, uint32_t seed, bool grad = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> v(static_cast<std::size_t>(numel_of(shape)));
  for (float& x : v) x = u(rng);
  Tensor t = Tensor::from_host(be, std::move(shape), std::span<const float>(v));
  if (grad) t.requires_grad_();
  return t;
}

// One benchmark: `prepare` builds inputs on a backend and returns the timed step, which
// returns its result (compared across the backends) and may exclude work done before the
// timed part (e.g. the forward of a backward benchmark) by calling `mark()` when it starts.
struct Workload {
  std::string name;
  std::string what;
  double flops = 0;  // per run; 0 for memory-bound ops (then bytes)
  double bytes = 0;
  std::function<std::function<Tensor(const std::function<void()>& mark)>(Backend&)> prepare;
};

constexpr int64_t kHeads = 4, kQ = 576, kK = 512, kDim = 256, kHeadDim = 64;

double attention_flops(int64_t lq, int64_t lk, int64_t c) { return 4.0 * double(lq) * double(lk) * double(c); }

// Fusion block: image tokens attend to themselves and to the points, points likewise to the image.
double layer_flops(int64_t lx, int64_t lc, int64_t c, int64_t hidden) {
  const double proj = 2.0 * double(c) * double(c);
  return 4 * proj * lx + attention_flops(lx, lx, c)                    // self
         + 2 * proj * lx + 2 * proj * lc + attention_flops(lx, lc, c)  // cross
         + 2.0 * 2.0 * double(lx) * double(c) * double(hidden);        // MLP
}

std::vector<Workload> workloads() {
  std::vector<Workload> w;
  const double att = attention_flops(kQ, kK, kHeads * kHeadDim);
  w.push_back({"attention_fwd", "fused attention, 4 heads, 576 q, 512 k, d 64", att, 0, [](Backend& be) {
                 auto q = random_tensor(be, {1, kQ, kHeads * kHeadDim}, 1),
                      k = random_tensor(be, {1, kK, kHeads * kHeadDim}, 2),
                      v = random_tensor(be, {1, kK, kHeads * kHeadDim}, 3);
                 return std::function<Tensor(const std::function<void()>&)>([=](const std::function<void()>&) {
                   NoGradGuard ng;
                   return attention(q, k, v, kHeads).out;
                 });
               }});
  w.push_back({"attention_unfused", "baseline: batched QK^T GEMM + softmax + PV GEMM, heads (4, L, 64)", att, 0,
               [](Backend& be) {
                 auto q = random_tensor(be, {kHeads, kQ, kHeadDim}, 1),
                      k = random_tensor(be, {kHeads, kK, kHeadDim}, 2),
                      v = random_tensor(be, {kHeads, kK, kHeadDim}, 3);
                 return std::function<Tensor(const std::function<void()>&)>([=](const std::function<void()>&) {
                   NoGradGuard ng;
                   return matmul(softmax(scale(matmul(q, k, false, true), 0.125f)), v);
                 });
               }});
  w.push_back(
      {"attention_bwd", "its backward (recomputes P; flops counted as 5 products)", 1.25 * att, 0, [](Backend& be) {
         auto q = random_tensor(be, {1, kQ, kHeads * kHeadDim}, 1, true),
              k = random_tensor(be, {1, kK, kHeads * kHeadDim}, 2, true),
              v = random_tensor(be, {1, kK, kHeads * kHeadDim}, 3, true);
         auto g = random_tensor(be, {1, kQ, kHeads * kHeadDim}, 4);
         return std::function<Tensor(const std::function<void()>&)>([=](const std::function<void()>& mark) {
           for (Tensor t : {q, k, v}) t.zero_grad();  // time the backward, not accumulation
           Tensor o = attention(q, k, v, kHeads).out;
           o.backend().finish();
           mark();
           backward(o, g);
           return q.grad();
         });
       }});
  const int64_t hidden = 2 * kDim;
  const double block = layer_flops(kQ, kK, kDim, hidden) + layer_flops(kK, kQ, kDim, hidden);
  auto fusion = [hidden](bool train) {
    return [hidden, train](Backend& be) {
      auto img_layer = std::make_shared<nn::TransformerLayer>(nn::Scope::root(be, 10), kDim, kHeads, hidden, true);
      auto pts_layer = std::make_shared<nn::TransformerLayer>(nn::Scope::root(be, 50), kDim, kHeads, hidden, true);
      auto img = random_tensor(be, {1, kQ, kDim}, 5), pts = random_tensor(be, {1, kK, kDim}, 6);
      return std::function<Tensor(const std::function<void()>&)>([=](const std::function<void()>&) {
        if (!train) {
          NoGradGuard ng;
          Tensor a = (*img_layer)(img, pts);
          return (*pts_layer)(pts, a);
        }
        for (auto* layer : {img_layer.get(), pts_layer.get()})
          for (Tensor p : layer->parameters()) p.zero_grad();
        Tensor a = (*img_layer)(img, pts);
        Tensor b = (*pts_layer)(pts, a);
        backward({{a, Tensor()}, {b, Tensor()}});
        return img_layer->self_attn.q.weight.grad();
      });
    };
  };
  w.push_back(
      {"fusion_fwd", "fusion block fwd (self+cross both ways, C 256, 576 + 512 tokens)", block, 0, fusion(false)});
  w.push_back({"fusion_fwd_bwd", "fusion block fwd + bwd", 3 * block, 0, fusion(true)});
  const int64_t H = 144, W = 256;
  // conv2d 3x3 64 -> 64 or depthwise 3x3 over 96 channels at 144x256: the forward, or the
  // backward (timed from mark(), after its forward) returning a gradient to compare.
  auto conv = [](bool depthwise, bool timed_backward) {
    return [depthwise, timed_backward](Backend& be) {
      const int64_t C = depthwise ? 96 : 64;
      const uint32_t seed = depthwise ? 10 : 7;
      auto x = random_tensor(be, {1, C, H, W}, seed, timed_backward);
      auto wt = random_tensor(be, {C, depthwise ? 1 : C, 3, 3}, seed + 1, timed_backward);
      auto b = random_tensor(be, {C}, seed + 2, timed_backward);
      auto g = random_tensor(be, {1, C, H, W}, depthwise ? 16 : 15);
      auto apply = [=] { return depthwise ? depthwise_conv2d(x, wt, b, 1, 1) : conv2d(x, wt, b, 1, 1); };
      return std::function<Tensor(const std::function<void()>&)>([=](const std::function<void()>& mark) {
        if (!timed_backward) {
          NoGradGuard ng;
          return apply();
        }
        for (Tensor t : {x, wt, b}) t.zero_grad();
        Tensor y = apply();
        y.backend().finish();
        mark();
        backward(y, g);
        return depthwise ? x.grad() : wt.grad();
      });
    };
  };
  const double conv_flops = 2.0 * 64 * 64 * 9 * H * W, depthwise_bytes = 2.0 * 96 * H * W * 4;
  w.push_back({"conv2d_3x3", "conv2d 3x3 64->64 at 144x256 (im2col + GEMM; Vulkan GPUs: implicit GEMM)", conv_flops, 0,
               conv(false, false)});
  w.push_back({"depthwise_3x3", "depthwise 3x3 at 144x256x96", 0, depthwise_bytes, conv(true, false)});
  w.push_back({"conv2d_3x3_bwd", "its backward (input and weight gradients)", 2 * conv_flops, 0, conv(false, true)});
  w.push_back(
      {"depthwise_3x3_bwd", "its backward (input and weight gradients)", 0, 2 * depthwise_bytes, conv(true, true)});
  w.push_back({"cosine_window_argmax", "cosine sim 512 x (18x32x256) + window soft-argmax r=2",
               2.0 * 512 * 18 * 32 * 256, 0, [](Backend& be) {
                 auto v = random_tensor(be, {512, 256}, 13), f = random_tensor(be, {256, 18, 32}, 14);
                 return std::function<Tensor(const std::function<void()>&)>([=](const std::function<void()>&) {
                   NoGradGuard ng;
                   return window_soft_argmax(cosine_similarity_map(v, f), 2, 0.1f);
                 });
               }});
  // Memory-bound passes: a residual add of the fusion (576 x 128) and of an image map, and
  // TF's one-sided SAME pad before a stride-2 convolution of the backbone.
  auto add = [](int64_t rows, int64_t cols) {
    return [rows, cols](Backend& be) {
      auto a = random_tensor(be, {rows, cols}, 17), b = random_tensor(be, {rows, cols}, 18);
      return std::function<Tensor(const std::function<void()>&)>([=](const std::function<void()>&) {
        NoGradGuard ng;
        return tensor::add(a, b);
      });
    };
  };
  w.push_back({"add_576x128", "residual add, 576 x 128", 0, 3.0 * 576 * 128 * 4, add(576, 128)});
  w.push_back({"add_96x144x256", "add, 96 x 144 x 256", 0, 3.0 * 96 * H * W * 4, add(96, H * W)});
  w.push_back({"pad2d_16x144x256", "pad2d one row and column after, 16 x 144 x 256", 0, 2.0 * 16 * H * W * 4,
               [](Backend& be) {
                 auto x = random_tensor(be, {1, 16, H, W}, 19);
                 return std::function<Tensor(const std::function<void()>&)>([=](const std::function<void()>&) {
                   NoGradGuard ng;
                   return pad2d(x, 0, 1, 0, 1);
                 });
               }});
  return w;
}

struct Timing {
  double ms = 0, ms_wall = 0;
  std::vector<float> result;  // of the last run
};

Timing time_workload(Backend& be, const Workload& w, int runs, vk::Context* ctx) {
  Arena arena(be);  // from the second run on, intermediates reuse the first run's memory
  auto step = w.prepare(be);
  be.finish();
  double t0 = 0;
  auto mark = [&] {
    if (ctx) ctx->profiler().reset();
    t0 = now_ms();
  };
  // Warm-up: the first dispatch of each kernel pays its JIT compile on lavapipe.
  mark();
  step(mark);
  be.finish();
  clear_tape();
  std::vector<double> wall, stamps;
  Tensor result;
  for (int r = 0; r < runs; ++r) {
    mark();
    result = step(mark);
    be.finish();
    wall.push_back(now_ms() - t0);
    if (ctx && ctx->profiling()) stamps.push_back(ctx->profiler().total_us() * 1e-3);
    clear_tape();
  }
  Timing t;
  t.result = result.to_host();
  t.ms_wall = median(wall);
  t.ms = stamps.empty() ? t.ms_wall : median(stamps);
  return t;
}

int run_bench_ops(const Args& args) {
  ArgParser parser(
      "Usage: trafficloc bench ops [options]\n\n"
      "Times the network's heavy ops on the Vulkan device and on the CPU backend in one run.\n"
      "Milliseconds are medians over --runs runs after one warm-up; Vulkan time is the sum of\n"
      "the GPU timestamps of its dispatches (wall time next to it). GFLOP/s for compute-bound\n"
      "ops, GB/s (input + output bytes) for memory-bound ones.",
      {device_option(),
       device_profile_option(),
       integer_option("runs", "timed runs per op and backend", "5", 1),
       threads_option("CPU threads (0 = all)"),
       {"only", "comma-separated op names to run (default: all)", true, ""},
       flag_option("json", "print JSON instead of a table"),
       flag_option("load", "time every op twice: quiet, then with a busy process spinning on one core"),
       {"profile", "write a Chrome trace of the Vulkan dispatches to this file and print the per-kernel table", true,
        ""}});
  if (!parser.parse(args)) return 0;
  const int runs = parser.get_int("runs");
  check_output_file(parser.get("profile"), "profile", true);
  const bool json = parser.has("json");
  const bool load = parser.has("load");
  std::vector<Workload> all = workloads();
  if (auto only = parser.value("only")) {
    std::vector<Workload> keep;
    for (const std::string& name : list_value(*only, "only")) {
      auto it = std::find_if(all.begin(), all.end(), [&](const Workload& w) { return w.name == name; });
      if (it == all.end()) {
        std::string names;
        for (const auto& w : all) names += " " + w.name;
        throw UsageError("--only: unknown op '" + name + "'; known:" + names);
      }
      keep.push_back(*it);
    }
    all = keep;
  }

  vk::ContextOptions vo;
  vo = vulkan_options(parser);
  vo.profiling = true;
  vk::VulkanBackend vkb(vo);
  cpu::CpuBackend cpub(parser.get_int("threads"));
  vk::Profiler all_events;

  struct Row {
    Timing cpu, vk;
    double rel = 0;  // max |vk - cpu| / max |cpu| of the result
  };
  auto measure = [&](const Workload& w) {
    Row r;
    // CPU first: the Vulkan driver may compile and cache shaders on background threads after
    // a kernel's first use, which would disturb CPU timings taken right after it.
    r.cpu = time_workload(cpub, w, runs, nullptr);
    r.vk = time_workload(vkb, w, runs, &vkb.context());
    for (const auto& e : vkb.context().profiler().events()) all_events.add(e);
    double err = 0, mag = 0;
    for (std::size_t i = 0; i < r.cpu.result.size() && i < r.vk.result.size(); ++i) {
      err = std::max(err, double(std::abs(r.vk.result[i] - r.cpu.result[i])));
      mag = std::max(mag, double(std::abs(r.cpu.result[i])));
    }
    r.rel = mag > 0 ? err / mag : err;
    return r;
  };
  std::vector<Row> quiet, loaded;
  for (const Workload& w : all) quiet.push_back(measure(w));
  if (load) {
    BusyNeighbour neighbour;  // one process spinning on one core, for the second pass only
    for (const Workload& w : all) loaded.push_back(measure(w));
  }

  nlohmann::json out = nlohmann::json::array();
  if (!json) {
    std::cout << "vulkan: " << vkb.context().device().name << "\ncpu:    " << cpub.name() << "\n";
    if (load)
      std::cout << "loaded: the same ops again with one busy process spinning beside them\n\n"
                << format("%-22s %10s %10s %7s %10s %10s %7s %9s  %s\n", "op", "cpu quiet", "cpu loaded", "x",
                          "vk quiet", "vk loaded", "x", "vk/cpu L", "what");
    else
      std::cout << "\n"
                << format("%-22s %10s %10s %10s %10s %10s %8s %8s  %s\n", "op", "vk ms", "vk wall", "vk rate", "cpu ms",
                          "cpu rate", "vk/cpu", "rel diff", "what");
  }
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Workload& w = all[i];
    const Row& q = quiet[i];
    const bool compute = w.flops > 0;
    const double amount = compute ? w.flops * 1e-6 : w.bytes * 1e-6;  // per ms -> G/s
    const char* unit = compute ? "GFLOP/s" : "GB/s";
    if (json) {
      nlohmann::json v{{"op", w.name},
                       {"what", w.what},
                       {"backend", "vulkan"},
                       {"device", vkb.context().device().name},
                       {"ms", q.vk.ms},
                       {"ms_wall", q.vk.ms_wall},
                       {"rate", amount / q.vk.ms},
                       {"unit", unit},
                       {"max_rel_diff_vs_cpu", q.rel}};
      nlohmann::json c{{"op", w.name},          {"what", w.what}, {"backend", "cpu"},
                       {"device", cpub.name()}, {"ms", q.cpu.ms}, {"rate", amount / q.cpu.ms},
                       {"unit", unit}};
      if (load) {
        v["ms_loaded"] = loaded[i].vk.ms;
        c["ms_loaded"] = loaded[i].cpu.ms;
      }
      out.push_back(v);
      out.push_back(c);
    } else if (load) {
      const Row& l = loaded[i];
      std::cout << format("%-22s %10.3f %10.3f %7.2f %10.3f %10.3f %7.2f %9.2f  %s\n", w.name.c_str(), q.cpu.ms,
                          l.cpu.ms, l.cpu.ms / q.cpu.ms, q.vk.ms, l.vk.ms, l.vk.ms / q.vk.ms, l.cpu.ms / l.vk.ms,
                          w.what.c_str());
    } else {
      std::cout << format("%-22s %10.3f %10.3f %10.1f %10.3f %10.1f %8.3f %8.1e  %s (%s)\n", w.name.c_str(), q.vk.ms,
                          q.vk.ms_wall, amount / q.vk.ms, q.cpu.ms, amount / q.cpu.ms, q.cpu.ms / q.vk.ms, q.rel,
                          w.what.c_str(), unit);
    }
  }
  if (json)
    std::cout << out.dump(2) << "\n";
  else if (load)
    std::cout << "\nx = loaded / quiet time; vk/cpu L = CPU time / Vulkan time with the neighbour (above 1: Vulkan\n"
                 "faster). Milliseconds: medians of --runs runs.\n";
  else
    std::cout << "\nvk/cpu = CPU time / Vulkan time (above 1: Vulkan faster); rel diff = max |vk - cpu| / max |cpu|\n"
                 "of the op's result (the backward rows: a gradient)\n";
  if (auto path = parser.value("profile")) {
    StagedOutputs outputs;
    all_events.write_chrome_trace(outputs.staged(*path));
    outputs.commit();
    (json ? std::cerr : std::cout) << "\n" << all_events.format_table() << "trace written to " << *path << "\n";
  }
  return 0;
}

}  // namespace

TRAFFICLOC_COMMAND(bench_ops, "bench ops", "network op speed on Vulkan and the CPU backend", run_bench_ops);

}  // namespace trafficloc::cli
