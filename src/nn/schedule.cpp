#include "trafficloc/nn/schedule.hpp"

#include <cmath>

#include "trafficloc/core/error.hpp"

namespace trafficloc::nn {

float step_decay_lr(float base, int64_t epoch, int64_t every, float factor) {
  TL_CHECK(every > 0 && epoch >= 0, "step_decay_lr: bad epoch " << epoch << " / period " << every);
  return base * std::pow(factor, float(epoch / every));
}

float warmup_lr(float lr, int64_t step, int64_t warmup) {
  if (warmup <= 0 || step >= warmup) return lr;
  return lr * float(step + 1) / float(warmup);
}

float linear_decay_lr(float lr, int64_t step, int64_t total) {
  TL_CHECK(total > 0 && step >= 0, "linear_decay_lr: bad step " << step << " of " << total);
  if (step >= total) return 0.f;
  return float(double(lr) * (1.0 - double(step) / double(total)));
}

}  // namespace trafficloc::nn
