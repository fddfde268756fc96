#include "trafficloc/tensor/shape_ops.hpp"

#include "kernels.hpp"
#include "trafficloc/tensor/autograd.hpp"

namespace trafficloc::tensor {

using namespace detail;

Tensor reshape(const Tensor& x, Shape shape) {
  Tensor y = x.view(std::move(shape));
  if (should_record({&x})) {
    record("reshape", {x}, {&y}, [s = x.shape()](const std::vector<Tensor>& g) {
      return std::vector<Tensor>{g[0].view(s)};
    });
  }
  return y;
}

Tensor slice_rows(const Tensor& x, int64_t begin, int64_t end) {
  Tensor y = x.rows(begin, end);
  if (should_record({&x})) {
    record("slice_rows", {x}, {&y}, [x, begin, end](const std::vector<Tensor>& g) {
      Tensor gx = zeros_like(x);
      if (g[0].numel()) {
        const int64_t row = x.numel() / x.dim(0);
        Tensor dst = gx.rows(begin, end);
        kernels_for(x).copy2d(g[0], row, dst, row, end - begin, row);
      }
      return std::vector<Tensor>{gx};
    });
  }
  return y;
}

}  // namespace trafficloc::tensor
