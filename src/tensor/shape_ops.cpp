#include "trafficloc/tensor/shape_ops.hpp"

#include <algorithm>
#include <numeric>

#include "kernels.hpp"
#include "trafficloc/core/error.hpp"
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

namespace {

// y = x with its axes permuted (y's axis i is x's axis perm[i]), perm already validated.
Tensor permute_raw(const Tensor& x, const std::vector<int>& perm) {
  Shape out;
  for (int a : perm) out.push_back(x.shape()[a]);
  Tensor y = empty_like(x, out, x.dtype());
  if (y.numel() == 0) return y;
  std::vector<int64_t> stride(x.rank(), 1);
  for (int a = x.rank() - 2; a >= 0; --a) stride[a] = stride[a + 1] * x.shape()[a + 1];
  // Size-1 axes dropped, and output axes that are also adjacent (in order) in x merged.
  std::vector<int64_t> shape, strides;
  for (int a : perm) {
    const int64_t n = x.shape()[a];
    if (n == 1) continue;
    if (!shape.empty() && strides.back() == stride[a] * n) {
      shape.back() *= n;
      strides.back() = stride[a];
    } else {
      shape.push_back(n);
      strides.push_back(stride[a]);
    }
  }
  if (shape.empty() || (shape.size() == 1 && strides[0] == 1)) {
    kernels_for(x).copy2d(x, 0, y, 0, 1, y.numel());  // the order is unchanged
    return y;
  }
  TL_CHECK(shape.size() <= 8, "permute: " << shape.size() << " axes after merging, the kernel takes 8");
  kernels_for(x).permute(x, y, shape, strides);
  return y;
}

}  // namespace

Tensor permute(const Tensor& x, const std::vector<int>& dims) {
  check_real(x, "permute");
  TL_CHECK(static_cast<int>(dims.size()) == x.rank(),
           "permute: " << dims.size() << " axes given for a tensor of rank " << x.rank());
  std::vector<int> perm, inverse(x.rank(), -1);
  for (int i = 0; i < x.rank(); ++i) {
    const int a = normalize_axis(dims[i], x.rank());
    TL_CHECK(inverse[a] < 0, "permute: axis " << dims[i] << " appears twice");
    inverse[a] = i;
    perm.push_back(a);
  }
  Tensor y = permute_raw(x, perm);
  if (should_record({&x})) {
    record("permute", {x}, {&y}, [inverse](const std::vector<Tensor>& g) {
      return std::vector<Tensor>{permute_raw(g[0], inverse)};
    });
  }
  return y;
}

Tensor transpose(const Tensor& x, int axis0, int axis1) {
  TL_CHECK(x.defined(), "transpose: undefined tensor");
  std::vector<int> dims(x.rank());
  std::iota(dims.begin(), dims.end(), 0);
  std::swap(dims[normalize_axis(axis0, x.rank())], dims[normalize_axis(axis1, x.rank())]);
  return permute(x, dims);
}

Tensor concat(const std::vector<Tensor>& xs, int axis) {
  TL_CHECK(!xs.empty(), "concat: no inputs");
  const Tensor& f = xs.front();
  check_real(f, "concat");
  TL_CHECK(f.rank() >= 1, "concat: inputs need rank >= 1");
  const int a = normalize_axis(axis, f.rank());
  int64_t total = 0;
  for (const Tensor& x : xs) {
    check_real(x, "concat");
    check_same_backend(f, x, "concat");
    TL_CHECK(x.dtype() == f.dtype() && x.rank() == f.rank(), "concat: mixed inputs");
    for (int i = 0; i < x.rank(); ++i)
      TL_CHECK(i == a || x.shape()[i] == f.shape()[i],
               "concat: " << to_string(x.shape()) << " does not fit " << to_string(f.shape())
                          << " along axis " << axis);
    total += x.shape()[a];
  }
  // Each input is an (outer, n_i * inner) block of columns of y's (outer, total * inner) rows.
  int64_t outer = 1, inner = 1;
  for (int i = 0; i < a; ++i) outer *= f.shape()[i];
  for (int i = a + 1; i < f.rank(); ++i) inner *= f.shape()[i];
  Shape shape = f.shape();
  shape[a] = total;
  Tensor y = empty_like(f, shape, f.dtype());
  std::vector<int64_t> starts;
  int64_t c0 = 0;
  for (const Tensor& x : xs) {
    starts.push_back(c0);
    if (x.numel()) {
      Tensor dst = y.view({y.numel()}).rows(c0 * inner, y.numel());
      kernels_for(f).copy2d(x, x.shape()[a] * inner, dst, total * inner, outer, x.shape()[a] * inner);
    }
    c0 += x.shape()[a];
  }
  if (should_record(xs)) {
    std::vector<Shape> shapes;
    std::vector<bool> wanted;
    for (const Tensor& x : xs) {
      shapes.push_back(x.shape());
      wanted.push_back(x.requires_grad());
    }
    record("concat", xs, {&y}, [shapes, wanted, starts, a, outer, inner, total](const std::vector<Tensor>& g) {
      std::vector<Tensor> out;
      for (std::size_t i = 0; i < shapes.size(); ++i) {
        if (!wanted[i]) {
          out.emplace_back();
          continue;
        }
        Tensor gx = Tensor::empty(g[0].backend(), shapes[i], g[0].dtype());
        if (gx.numel()) {
          const int64_t cols = shapes[i][a] * inner;
          Tensor src = g[0].view({g[0].numel()}).rows(starts[i] * inner, g[0].numel());
          kernels_for(gx).copy2d(src, total * inner, gx, cols, outer, cols);
        }
        out.push_back(gx);
      }
      return out;
    });
  }
  return y;
}

}  // namespace trafficloc::tensor
