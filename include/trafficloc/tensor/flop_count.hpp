#pragma once
// Counts the arithmetic of the tensor ops run on this thread while a FlopCount is alive:
// GEMMs (and with them linear layers and im2col convolutions), implicit and depthwise
// convolutions and fused attention, as 2 flops per multiply-add. Benchmarks use it to put
// GFLOP per forward and the achieved GFLOP/s next to the GEMM rate. Counts nest: an inner
// counter's work is also added to the outer one.
namespace trafficloc::tensor {

class FlopCount {
 public:
  FlopCount();
  ~FlopCount();
  FlopCount(const FlopCount&) = delete;
  FlopCount& operator=(const FlopCount&) = delete;

  double flops() const { return flops_; }
  double gflop() const { return flops_ * 1e-9; }

  // Adds to every counter alive on this thread; called by the ops.
  static void add(double flops);

 private:
  double flops_ = 0;
  FlopCount* outer_;
};

}  // namespace trafficloc::tensor
