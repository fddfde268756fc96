#pragma once
// Row gathering and scattering by host-side indices (point groups).
#include <cstdint>
#include <span>

#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::tensor {

// x (R, C) -> (len(index), C), row i = x[index[i]]. Backward sums repeated rows.
Tensor gather_rows(const Tensor& x, std::span<const int32_t> index);

enum class ScatterMode { Max, Mean };
// x (R, C) -> (groups, C): row g reduces the rows r with group_of_row[r] == g (empty: 0).
// Max differentiates into the (first) maximal row per channel.
Tensor scatter_rows(const Tensor& x, std::span<const int32_t> group_of_row, int64_t groups,
                    ScatterMode mode);

}  // namespace trafficloc::tensor
