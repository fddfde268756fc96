// CPU kernels: axis permutation, row gather/scatter by index and window soft-argmax.
#include <cmath>
#include <limits>

#include "cpu_kernels.hpp"
#include "host_ptr.hpp"

namespace trafficloc::tensor::cpu {

void CpuKernels::permute(const Tensor& x, const Tensor& y, const std::vector<int64_t>& shape,
                         const std::vector<int64_t>& strides) {
  const int nt = threads_of(x);
  const int r = static_cast<int>(shape.size());
  const int64_t last = shape[r - 1], last_stride = strides[r - 1], rows = y.numel() / last;
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    T* py = ptr<T>(y);
    parallel_for(nt, rows, grain_for(1 << 15, y.numel() / std::max<int64_t>(1, rows)),
                 [&](int64_t row_begin, int64_t row_end) {
                   for (int64_t row = row_begin; row < row_end; ++row) {
                     int64_t rest = row, src = 0;
                     for (int j = r - 2; j >= 0; --j) {
                       src += rest % shape[j] * strides[j];
                       rest /= shape[j];
                     }
                     T* out = py + row * last;
                     for (int64_t c = 0; c < last; ++c) out[c] = px[src + c * last_stride];
                   }
                 });
  });
}

void CpuKernels::gather_rows(const Tensor& x, const Tensor& index, const Tensor& y, int64_t M, int64_t C) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    const int32_t* pi = ptr<int32_t>(index);
    T* py = ptr<T>(y);
    parallel_for(nt, M, grain_for(1 << 15, C), [&](int64_t m_begin, int64_t m_end) {
      for (int64_t m = m_begin; m < m_end; ++m)
        for (int64_t c = 0; c < C; ++c) py[m * C + c] = px[int64_t(pi[m]) * C + c];
    });
  });
}

void CpuKernels::gather_rows_backward(const Tensor& gy, const Tensor& offsets, const Tensor& positions,
                                      const Tensor& gx, int64_t R, int64_t C) {
  const int nt = threads_of(gy);
  real_dispatch(gy, [&](auto tag_) {
    using T = decltype(tag_);
    const T* pg = ptr<T>(gy);
    const int32_t* po = ptr<int32_t>(offsets);
    const int32_t* pp = ptr<int32_t>(positions);
    T* px = ptr<T>(gx);
    parallel_for(nt, R, grain_for(1 << 15, C), [&](int64_t r_begin, int64_t r_end) {
      for (int64_t r = r_begin; r < r_end; ++r)
        for (int64_t c = 0; c < C; ++c) {
          T acc = 0;
          for (int32_t e = po[r]; e < po[r + 1]; ++e) acc += pg[int64_t(pp[e]) * C + c];
          px[r * C + c] = acc;
        }
    });
  });
}

void CpuKernels::scatter_rows(bool max, const Tensor& x, const Tensor& offsets, const Tensor& members, const Tensor& y,
                              const Tensor& argmax, int64_t G, int64_t C) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    const int32_t* po = ptr<int32_t>(offsets);
    const int32_t* pm = ptr<int32_t>(members);
    T* py = ptr<T>(y);
    int32_t* pa = ptr<int32_t>(argmax);
    parallel_for(nt, G, grain_for(1 << 12, C), [&](int64_t g_begin, int64_t g_end) {
      for (int64_t g = g_begin; g < g_end; ++g)
        for (int64_t c = 0; c < C; ++c) {
          const int32_t b = po[g], e = po[g + 1];
          if (max) {
            T best = e > b ? -std::numeric_limits<T>::infinity() : T(0);
            int32_t at = -1;
            for (int32_t k = b; k < e; ++k) {
              const T v = px[int64_t(pm[k]) * C + c];
              if (v > best) {
                best = v;
                at = pm[k];
              }
            }
            py[g * C + c] = best;
            pa[g * C + c] = at;
          } else {
            T acc = 0;
            for (int32_t k = b; k < e; ++k) acc += px[int64_t(pm[k]) * C + c];
            py[g * C + c] = e > b ? acc / T(e - b) : T(0);
          }
        }
    });
  });
}

void CpuKernels::scatter_rows_backward(bool max, const Tensor& gy, const Tensor& group_of_row, const Tensor& offsets,
                                       const Tensor& argmax, const Tensor& gx, int64_t R, int64_t C) {
  const int nt = threads_of(gy);
  real_dispatch(gy, [&](auto tag_) {
    using T = decltype(tag_);
    const T* pg = ptr<T>(gy);
    const int32_t* pr = ptr<int32_t>(group_of_row);
    const int32_t* po = ptr<int32_t>(offsets);
    const int32_t* pa = ptr<int32_t>(argmax);
    T* px = ptr<T>(gx);
    parallel_for(nt, R, grain_for(1 << 15, C), [&](int64_t r_begin, int64_t r_end) {
      for (int64_t r = r_begin; r < r_end; ++r)
        for (int64_t c = 0; c < C; ++c) {
          const int64_t g = pr[r];
          T v = 0;
          if (g >= 0) {
            if (max)
              v = pa[g * C + c] == r ? pg[g * C + c] : T(0);
            else
              v = pg[g * C + c] / T(po[g + 1] - po[g]);
          }
          px[r * C + c] = v;
        }
    });
  });
}

void CpuKernels::window_soft_argmax(const Tensor& s, const Tensor& y, const Tensor& centre, int64_t M, int64_t H,
                                    int64_t W, int64_t radius, float inv_temperature) {
  const int nt = threads_of(s);
  real_dispatch(s, [&](auto tag_) {
    using T = decltype(tag_);
    const T* ps = ptr<T>(s);
    T* py = ptr<T>(y);
    int32_t* pc = ptr<int32_t>(centre);
    parallel_for(nt, M, grain_for(1 << 15, H * W), [&](int64_t m_begin, int64_t m_end) {
      for (int64_t m = m_begin; m < m_end; ++m) {
        const T* map = ps + m * H * W;
        int64_t at = 0;
        for (int64_t i = 1; i < H * W; ++i)
          if (map[i] > map[at]) at = i;
        pc[m] = static_cast<int32_t>(at);
        const int64_t cy = at / W, cx = at % W;
        const int64_t y0 = std::max<int64_t>(0, cy - radius), y1 = std::min(H - 1, cy + radius);
        const int64_t x0 = std::max<int64_t>(0, cx - radius), x1 = std::min(W - 1, cx + radius);
        const T mx = map[at] * T(inv_temperature);
        T z = 0, su = 0, sv = 0;
        for (int64_t yy = y0; yy <= y1; ++yy)
          for (int64_t xx = x0; xx <= x1; ++xx) {
            const T e = std::exp(map[yy * W + xx] * T(inv_temperature) - mx);
            z += e;
            su += e * T(xx);
            sv += e * T(yy);
          }
        py[2 * m] = su / z;
        py[2 * m + 1] = sv / z;
      }
    });
  });
}

void CpuKernels::window_soft_argmax_backward(const Tensor& s, const Tensor& centre, const Tensor& y, const Tensor& gy,
                                             const Tensor& gs, int64_t M, int64_t H, int64_t W, int64_t radius,
                                             float inv_temperature) {
  const int nt = threads_of(s);
  real_dispatch(s, [&](auto tag_) {
    using T = decltype(tag_);
    const T* ps = ptr<T>(s);
    const int32_t* pc = ptr<int32_t>(centre);
    const T* py = ptr<T>(y);
    const T* pg = ptr<T>(gy);
    T* pd = ptr<T>(gs);
    parallel_for(nt, M, grain_for(1 << 15, H * W), [&](int64_t m_begin, int64_t m_end) {
      for (int64_t m = m_begin; m < m_end; ++m) {
        const T* map = ps + m * H * W;
        T* dmap = pd + m * H * W;
        const int64_t at = pc[m], cy = at / W, cx = at % W;
        const int64_t y0 = std::max<int64_t>(0, cy - radius), y1 = std::min(H - 1, cy + radius);
        const int64_t x0 = std::max<int64_t>(0, cx - radius), x1 = std::min(W - 1, cx + radius);
        const T mx = map[at] * T(inv_temperature);
        T z = 0;
        for (int64_t yy = y0; yy <= y1; ++yy)
          for (int64_t xx = x0; xx <= x1; ++xx) z += std::exp(map[yy * W + xx] * T(inv_temperature) - mx);
        for (int64_t i = 0; i < H * W; ++i) dmap[i] = 0;
        const T u = py[2 * m], v = py[2 * m + 1], gu = pg[2 * m], gv = pg[2 * m + 1];
        for (int64_t yy = y0; yy <= y1; ++yy)
          for (int64_t xx = x0; xx <= x1; ++xx) {
            const T p = std::exp(map[yy * W + xx] * T(inv_temperature) - mx) / z;
            dmap[yy * W + xx] = p * T(inv_temperature) * ((T(xx) - u) * gu + (T(yy) - v) * gv);
          }
      }
    });
  });
}

}  // namespace trafficloc::tensor::cpu
