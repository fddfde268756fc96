#include "trafficloc/tensor/flop_count.hpp"

namespace trafficloc::tensor {

namespace {
thread_local FlopCount* innermost = nullptr;
}

FlopCount::FlopCount() : outer_(innermost) { innermost = this; }

FlopCount::~FlopCount() { innermost = outer_; }

void FlopCount::add(double flops) {
  for (FlopCount* c = innermost; c; c = c->outer_) c->flops_ += flops;
}

}  // namespace trafficloc::tensor
