#pragma once
// Learning-rate schedules, evaluated on the host each step.
#include <cstdint>

namespace trafficloc::nn {

// base * factor^(floor(epoch / every)) (the paper: 5e-4 halved every 5 epochs).
float step_decay_lr(float base, int64_t epoch, int64_t every, float factor);
// Linear warm-up from 0 over `warmup` steps, then `lr`.
float warmup_lr(float lr, int64_t step, int64_t warmup);
// Linear decay to zero: lr * (1 - step / total) for step < total, 0 from `total` on (total > 0).
float linear_decay_lr(float lr, int64_t step, int64_t total);

}  // namespace trafficloc::nn
