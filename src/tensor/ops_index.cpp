// Row gather / scatter by host indices. The inverse maps (which output rows read a given
// input row) are built on the host, so the backward kernels need no atomics.
#include <vector>

#include "kernels.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/index.hpp"

namespace trafficloc::tensor {

using namespace detail;

namespace {

// CSR lists: for each key in [0, keys), the positions i with key_of[i] == key (negatives skipped).
void build_csr(std::span<const int32_t> key_of, int64_t keys, std::vector<int32_t>& offsets,
               std::vector<int32_t>& positions) {
  offsets.assign(static_cast<std::size_t>(keys) + 1, 0);
  for (int32_t k : key_of)
    if (k >= 0) ++offsets[static_cast<std::size_t>(k) + 1];
  for (int64_t k = 0; k < keys; ++k) offsets[k + 1] += offsets[k];
  positions.assign(static_cast<std::size_t>(offsets.back()), 0);
  std::vector<int32_t> fill(offsets.begin(), offsets.end() - 1);
  for (std::size_t i = 0; i < key_of.size(); ++i)
    if (key_of[i] >= 0) positions[static_cast<std::size_t>(fill[key_of[i]]++)] = static_cast<int32_t>(i);
}

Tensor upload_i32(Backend& be, const std::vector<int32_t>& v) {
  std::vector<int32_t> padded = v.empty() ? std::vector<int32_t>{0} : v;
  return Tensor::from_host(be, {static_cast<int64_t>(padded.size())}, std::span<const int32_t>(padded));
}

}  // namespace

Tensor gather_rows(const Tensor& x, std::span<const int32_t> index) {
  check_real(x, "gather_rows");
  TL_CHECK(x.rank() == 2, "gather_rows: x must be (R, C), got " << to_string(x.shape()));
  const int64_t R = x.dim(0), C = x.dim(1), M = static_cast<int64_t>(index.size());
  for (int32_t i : index) TL_CHECK(0 <= i && i < R, "gather_rows: index " << i << " out of [0, " << R << ")");
  Tensor y = empty_like(x, {M, C}, x.dtype());
  std::vector<int32_t> idx(index.begin(), index.end());
  Tensor idx_t = upload_i32(x.backend(), idx);
  if (y.numel()) kernels_for(x).gather_rows(x, idx_t, y, M, C);
  if (should_record({&x})) {
    std::vector<int32_t> offsets, positions;
    build_csr(index, R, offsets, positions);
    Tensor off_t = upload_i32(x.backend(), offsets), pos_t = upload_i32(x.backend(), positions);
    record("gather_rows", {x}, {&y}, [x, off_t, pos_t, R, C](const std::vector<Tensor>& g) {
      Tensor gx = empty_like(x);
      if (gx.numel()) kernels_for(x).gather_rows_backward(g[0], off_t, pos_t, gx, R, C);
      return std::vector<Tensor>{gx};
    });
  }
  return y;
}

Tensor scatter_rows(const Tensor& x, std::span<const int32_t> group_of_row, int64_t groups,
                    ScatterMode mode) {
  check_real(x, "scatter_rows");
  TL_CHECK(x.rank() == 2, "scatter_rows: x must be (R, C), got " << to_string(x.shape()));
  const int64_t R = x.dim(0), C = x.dim(1);
  TL_CHECK(static_cast<int64_t>(group_of_row.size()) == R,
           "scatter_rows: " << group_of_row.size() << " group ids for " << R << " rows");
  TL_CHECK(groups >= 0, "scatter_rows: negative group count");
  for (int32_t gi : group_of_row)
    TL_CHECK(-1 <= gi && gi < groups, "scatter_rows: group " << gi << " out of [-1, " << groups << ")");
  std::vector<int32_t> offsets, members;
  build_csr(group_of_row, groups, offsets, members);
  Backend& be = x.backend();
  Tensor off_t = upload_i32(be, offsets), mem_t = upload_i32(be, members);
  const bool is_max = mode == ScatterMode::Max;
  Tensor y = empty_like(x, {groups, C}, x.dtype());
  Tensor argmax = empty_like(x, {std::max<int64_t>(1, is_max ? groups * C : 1)}, DType::I32);
  if (y.numel()) kernels_for(x).scatter_rows(is_max, x, off_t, mem_t, y, argmax, groups, C);
  if (should_record({&x})) {
    std::vector<int32_t> gor(group_of_row.begin(), group_of_row.end());
    Tensor gor_t = upload_i32(be, gor);
    record(is_max ? "scatter_max" : "scatter_mean", {x}, {&y},
           [x, gor_t, off_t, argmax, is_max, R, C](const std::vector<Tensor>& g) {
             Tensor gx = empty_like(x);
             if (gx.numel()) kernels_for(x).scatter_rows_backward(is_max, g[0], gor_t, off_t, argmax, gx, R, C);
             return std::vector<Tensor>{gx};
           });
  }
  return y;
}

}  // namespace trafficloc::tensor
