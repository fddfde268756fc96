// CPU kernels: axis reductions (plain and masked), softmax, LayerNorm, L2 normalisation.
#include <cmath>
#include <limits>

#include "cpu_kernels.hpp"
#include "host_ptr.hpp"

namespace trafficloc::tensor::cpu {

void CpuKernels::reduce(ReduceOp op, const Tensor& x, int64_t outer, int64_t n, int64_t inner, const Tensor& y,
                        const Tensor& argmax) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    T* py = ptr<T>(y);
    int32_t* pi = ptr<int32_t>(argmax);
    parallel_for(nt, outer * inner, 256, [&](int64_t oi_begin, int64_t oi_end) {
      for (int64_t oi = oi_begin; oi < oi_end; ++oi) {
        const int64_t o = oi / inner, i = oi % inner;
        const T* row = px + o * n * inner + i;
        if (op == ReduceOp::Max) {
          T best = -std::numeric_limits<T>::infinity();
          int32_t at = 0;
          for (int64_t k = 0; k < n; ++k)
            if (row[k * inner] > best) {
              best = row[k * inner];
              at = static_cast<int32_t>(k);
            }
          py[oi] = best;
          pi[oi] = at;
        } else {
          T acc = 0;
          for (int64_t k = 0; k < n; ++k) acc += row[k * inner];
          py[oi] = op == ReduceOp::Mean ? acc / T(n) : acc;
        }
      }
    });
  });
}

void CpuKernels::reduce_backward(ReduceOp op, const Tensor& gy, const Tensor& argmax, int64_t outer, int64_t n,
                                 int64_t inner, const Tensor& gx) {
  const int nt = threads_of(gy);
  real_dispatch(gy, [&](auto tag_) {
    using T = decltype(tag_);
    const T* pg = ptr<T>(gy);
    const int32_t* pi = ptr<int32_t>(argmax);
    T* px = ptr<T>(gx);
    const int64_t total = outer * n * inner;
    parallel_for(nt, total, 1 << 15, [&](int64_t e_begin, int64_t e_end) {
      for (int64_t e = e_begin; e < e_end; ++e) {
        const int64_t i = e % inner, k = (e / inner) % n, o = e / (inner * n);
        const int64_t oi = o * inner + i;
        if (op == ReduceOp::Max)
          px[e] = pi[oi] == k ? pg[oi] : T(0);
        else
          px[e] = op == ReduceOp::Mean ? pg[oi] / T(n) : pg[oi];
      }
    });
  });
}

void CpuKernels::masked_reduce(ReduceOp op, const Tensor& x, const Tensor& mask, bool mask_broadcast, int64_t outer,
                               int64_t n, int64_t inner, const Tensor& y, const Tensor& aux) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    const int32_t* pm = ptr<int32_t>(mask);
    T* py = ptr<T>(y);
    int32_t* pa = ptr<int32_t>(aux);
    parallel_for(nt, outer * inner, grain_for(1 << 15, n), [&](int64_t oi_begin, int64_t oi_end) {
      for (int64_t oi = oi_begin; oi < oi_end; ++oi) {
        const int64_t o = oi / inner, i = oi % inner;
        const T* row = px + o * n * inner + i;
        const int32_t* mrow = mask_broadcast ? pm + o * n : pm + o * n * inner + i;
        const int64_t mstep = mask_broadcast ? 1 : inner;
        T acc = 0;
        int32_t count = 0, at = -1;
        for (int64_t k = 0; k < n; ++k) {
          if (mrow[k * mstep] == 0) continue;
          const T v = row[k * inner];
          if (op == ReduceOp::Max) {
            if (at < 0 || v > acc) {
              acc = v;
              at = static_cast<int32_t>(k);
            }
          } else {
            acc += v;
            ++count;
          }
        }
        if (op == ReduceOp::Mean && count > 0) acc /= T(count);
        py[oi] = acc;
        pa[oi] = op == ReduceOp::Max ? at : count;
      }
    });
  });
}

void CpuKernels::masked_reduce_backward(ReduceOp op, const Tensor& gy, const Tensor& mask, bool mask_broadcast,
                                        const Tensor& aux, int64_t outer, int64_t n, int64_t inner, const Tensor& gx) {
  const int nt = threads_of(gy);
  real_dispatch(gy, [&](auto tag_) {
    using T = decltype(tag_);
    const T* pg = ptr<T>(gy);
    const int32_t* pm = ptr<int32_t>(mask);
    const int32_t* pa = ptr<int32_t>(aux);
    T* px = ptr<T>(gx);
    const int64_t total = outer * n * inner;
    parallel_for(nt, total, 1 << 15, [&](int64_t e_begin, int64_t e_end) {
      for (int64_t e = e_begin; e < e_end; ++e) {
        const int64_t i = e % inner, k = (e / inner) % n, o = e / (inner * n);
        const int64_t oi = o * inner + i;
        if (op == ReduceOp::Max) {
          px[e] = pa[oi] == k ? pg[oi] : T(0);
        } else {
          const bool kept = pm[mask_broadcast ? o * n + k : e] != 0;
          px[e] = !kept ? T(0) : (op == ReduceOp::Mean ? pg[oi] / T(pa[oi]) : pg[oi]);
        }
      }
    });
  });
}

void CpuKernels::softmax(bool log, const Tensor& x, const Tensor& y, int64_t rows, int64_t cols) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    T* py = ptr<T>(y);
    parallel_for(nt, rows, grain_for(1 << 14, cols), [&](int64_t r_begin, int64_t r_end) {
      for (int64_t r = r_begin; r < r_end; ++r) {
        const T* xr = px + r * cols;
        T* yr = py + r * cols;
        T mx = -std::numeric_limits<T>::infinity();
        for (int64_t c = 0; c < cols; ++c) mx = std::max(mx, xr[c]);
        T s = 0;
        for (int64_t c = 0; c < cols; ++c) s += std::exp(xr[c] - mx);
        if (log) {
          const T lse = mx + std::log(s);
          for (int64_t c = 0; c < cols; ++c) yr[c] = xr[c] - lse;
        } else {
          for (int64_t c = 0; c < cols; ++c) yr[c] = std::exp(xr[c] - mx) / s;
        }
      }
    });
  });
}

void CpuKernels::softmax_backward(bool log, const Tensor& y, const Tensor& gy, const Tensor& gx, int64_t rows,
                                  int64_t cols) {
  const int nt = threads_of(y);
  real_dispatch(y, [&](auto tag_) {
    using T = decltype(tag_);
    const T* py = ptr<T>(y);
    const T* pg = ptr<T>(gy);
    T* px = ptr<T>(gx);
    parallel_for(nt, rows, grain_for(1 << 14, cols), [&](int64_t r_begin, int64_t r_end) {
      for (int64_t r = r_begin; r < r_end; ++r) {
        const T* yr = py + r * cols;
        const T* gr = pg + r * cols;
        T* xr = px + r * cols;
        T dot = 0;
        if (log) {
          for (int64_t c = 0; c < cols; ++c) dot += gr[c];
          for (int64_t c = 0; c < cols; ++c) xr[c] = gr[c] - std::exp(yr[c]) * dot;
        } else {
          for (int64_t c = 0; c < cols; ++c) dot += gr[c] * yr[c];
          for (int64_t c = 0; c < cols; ++c) xr[c] = yr[c] * (gr[c] - dot);
        }
      }
    });
  });
}

void CpuKernels::layer_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, float eps, const Tensor& y,
                            const Tensor& mean, const Tensor& rstd, int64_t rows, int64_t cols) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    const T* pgm = ptr<T>(gamma);
    const T* pbt = ptr<T>(beta);
    T* py = ptr<T>(y);
    T* pm = ptr<T>(mean);
    T* pr = ptr<T>(rstd);
    parallel_for(nt, rows, grain_for(1 << 14, cols), [&](int64_t r_begin, int64_t r_end) {
      for (int64_t r = r_begin; r < r_end; ++r) {
        const T* xr = px + r * cols;
        T mu = 0;
        for (int64_t c = 0; c < cols; ++c) mu += xr[c];
        mu /= T(cols);
        T var = 0;
        for (int64_t c = 0; c < cols; ++c) var += (xr[c] - mu) * (xr[c] - mu);
        var /= T(cols);
        const T rs = T(1) / std::sqrt(var + T(eps));
        pm[r] = mu;
        pr[r] = rs;
        for (int64_t c = 0; c < cols; ++c) py[r * cols + c] = (xr[c] - mu) * rs * pgm[c] + pbt[c];
      }
    });
  });
}

void CpuKernels::layer_norm_backward(const Tensor& x, const Tensor& gamma, const Tensor& mean, const Tensor& rstd,
                                     const Tensor& gy, const Tensor& gx, const Tensor& ggamma, const Tensor& gbeta,
                                     int64_t rows, int64_t cols) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    const T* pgm = ptr<T>(gamma);
    const T* pm = ptr<T>(mean);
    const T* pr = ptr<T>(rstd);
    const T* pg = ptr<T>(gy);
    T* pdx = ptr<T>(gx);
    T* pdg = ptr<T>(ggamma);
    T* pdb = ptr<T>(gbeta);
    parallel_for(nt, rows, grain_for(1 << 14, cols), [&](int64_t r_begin, int64_t r_end) {
      for (int64_t r = r_begin; r < r_end; ++r) {
        const T* xr = px + r * cols;
        const T* gr = pg + r * cols;
        T a = 0, b = 0;  // mean of dxhat, mean of dxhat * xhat
        for (int64_t c = 0; c < cols; ++c) {
          const T xh = (xr[c] - pm[r]) * pr[r];
          const T dxh = gr[c] * pgm[c];
          a += dxh;
          b += dxh * xh;
        }
        a /= T(cols);
        b /= T(cols);
        for (int64_t c = 0; c < cols; ++c) {
          const T xh = (xr[c] - pm[r]) * pr[r];
          pdx[r * cols + c] = pr[r] * (gr[c] * pgm[c] - a - xh * b);
        }
      }
    });
    parallel_for(nt, cols, grain_for(1 << 14, rows), [&](int64_t c_begin, int64_t c_end) {
      for (int64_t c = c_begin; c < c_end; ++c) {
        T sg = 0, sb = 0;
        for (int64_t r = 0; r < rows; ++r) {
          const T xh = (px[r * cols + c] - pm[r]) * pr[r];
          sg += pg[r * cols + c] * xh;
          sb += pg[r * cols + c];
        }
        pdg[c] = sg;
        pdb[c] = sb;
      }
    });
  });
}

void CpuKernels::l2_normalize(const Tensor& x, const Tensor& y, const Tensor& norm, int64_t outer, int64_t n,
                              int64_t inner, float eps) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    T* py = ptr<T>(y);
    T* pn = ptr<T>(norm);
    parallel_for(nt, outer * inner, grain_for(1 << 15, n), [&](int64_t oi_begin, int64_t oi_end) {
      for (int64_t oi = oi_begin; oi < oi_end; ++oi) {
        const int64_t o = oi / inner, i = oi % inner;
        const int64_t base = o * n * inner + i;
        T ss = 0;
        for (int64_t k = 0; k < n; ++k) ss += px[base + k * inner] * px[base + k * inner];
        const T nr = std::max(std::sqrt(ss), T(eps));
        pn[oi] = nr;
        for (int64_t k = 0; k < n; ++k) py[base + k * inner] = px[base + k * inner] / nr;
      }
    });
  });
}

void CpuKernels::l2_normalize_backward(const Tensor& y, const Tensor& norm, const Tensor& gy, const Tensor& gx,
                                       int64_t outer, int64_t n, int64_t inner) {
  const int nt = threads_of(y);
  real_dispatch(y, [&](auto tag_) {
    using T = decltype(tag_);
    const T* py = ptr<T>(y);
    const T* pn = ptr<T>(norm);
    const T* pg = ptr<T>(gy);
    T* px = ptr<T>(gx);
    parallel_for(nt, outer * inner, grain_for(1 << 15, n), [&](int64_t oi_begin, int64_t oi_end) {
      for (int64_t oi = oi_begin; oi < oi_end; ++oi) {
        const int64_t o = oi / inner, i = oi % inner;
        const int64_t base = o * n * inner + i;
        T dot = 0;
        for (int64_t k = 0; k < n; ++k) dot += pg[base + k * inner] * py[base + k * inner];
        // Where the norm was clamped to eps the map is linear: x / eps.
        T ss = 0;
        for (int64_t k = 0; k < n; ++k) ss += py[base + k * inner] * py[base + k * inner];
        const bool clamped = ss < T(0.999);
        for (int64_t k = 0; k < n; ++k) {
          const int64_t e = base + k * inner;
          px[e] = clamped ? pg[e] / pn[oi] : (pg[e] - py[e] * dot) / pn[oi];
        }
      }
    });
  });
}

}  // namespace trafficloc::tensor::cpu
