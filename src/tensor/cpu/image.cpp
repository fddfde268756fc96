// CPU kernels for image ops: im2col/col2im, depthwise convolution, 2x2 max-pool, bilinear x2.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "cpu_kernels.hpp"
#include "host_ptr.hpp"

namespace trafficloc::tensor::cpu {

namespace {
// Source coordinate of output index o for a x2 bilinear upsample, with half-pixel centres or
// TF's legacy o / 2.
inline void upsample_source(int64_t o, int64_t n, bool half_pixel, int64_t& i0, int64_t& i1, double& w1) {
  double s = half_pixel ? (double(o) + 0.5) / 2.0 - 0.5 : double(o) / 2.0;
  if (s < 0) s = 0;
  i0 = std::min<int64_t>(static_cast<int64_t>(s), n - 1);
  i1 = std::min<int64_t>(i0 + 1, n - 1);
  w1 = s - double(i0);
}

// img[y, x] += scale * rows[oy, ox] for every output position (oy, ox) whose tap (i, j) reads
// input pixel (y, x) = (oy * stride - pad + i, ox * stride - pad + j): the adjoint of one tap.
template <class T, class Geom>
void add_tap_transposed(const T* rows, T* img, const Geom& g, int64_t i, int64_t j, T scale = T(1)) {
  const int64_t lo = std::min(g.Wo, std::max<int64_t>(0, (g.pad - j + g.stride - 1) / g.stride));
  const int64_t last = g.W - 1 + g.pad - j;
  const int64_t hi = std::max(lo, last < 0 ? 0 : std::min<int64_t>(g.Wo, last / g.stride + 1));
  for (int64_t oy = 0; oy < g.Ho; ++oy) {
    const int64_t y = oy * g.stride - g.pad + i;
    if (y < 0 || y >= g.H) continue;
    const T* src = rows + oy * g.Wo;
    T* dst = img + y * g.W + j - g.pad;
    if (g.stride == 1)
      for (int64_t ox = lo; ox < hi; ++ox) dst[ox] += scale * src[ox];
    else
      for (int64_t ox = lo; ox < hi; ++ox) dst[ox * g.stride] += scale * src[ox];
  }
}
}  // namespace

void CpuKernels::im2col(const Tensor& x, const Tensor& cols, const ConvGeom& g) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    T* pc = ptr<T>(cols);
    const int64_t K = g.C * g.kh * g.kw, P = g.Ho * g.Wo;
    parallel_for_each(nt, g.N * K, grain_for(1 << 14, P), [&](int64_t nk) {
      const int64_t n = nk / K, kk = nk % K;
      const int64_t c = kk / (g.kh * g.kw), i = (kk / g.kw) % g.kh, j = kk % g.kw;
      const T* img = px + (n * g.C + c) * g.H * g.W;
      T* dst = pc + (n * K + kk) * P;
      // Output columns whose input column ox*stride - pad + j lies inside the image.
      const int64_t lo = std::min(g.Wo, std::max<int64_t>(0, (g.pad - j + g.stride - 1) / g.stride));
      const int64_t last = g.W - 1 + g.pad - j;
      const int64_t hi = std::max(lo, last < 0 ? 0 : std::min<int64_t>(g.Wo, last / g.stride + 1));
      for (int64_t oy = 0; oy < g.Ho; ++oy) {
        T* row = dst + oy * g.Wo;
        const int64_t y = oy * g.stride - g.pad + i;
        if (y < 0 || y >= g.H) {
          std::fill(row, row + g.Wo, T(0));
          continue;
        }
        const T* src = img + y * g.W + j - g.pad;
        std::fill(row, row + lo, T(0));
        if (g.stride == 1)
          std::copy(src + lo, src + hi, row + lo);
        else
          for (int64_t ox = lo; ox < hi; ++ox) row[ox] = src[ox * g.stride];
        std::fill(row + hi, row + g.Wo, T(0));
      }
    });
  });
}

void CpuKernels::col2im(const Tensor& cols, const Tensor& x, const ConvGeom& g) {
  const int nt = threads_of(cols);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* pc = ptr<T>(cols);
    T* px = ptr<T>(x);
    const int64_t K = g.C * g.kh * g.kw, P = g.Ho * g.Wo;
    // Each (n, c) plane adds its kh x kw column rows back into the image (the transpose of
    // im2col), one contiguous row segment at a time.
    parallel_for_each(nt, g.N * g.C, grain_for(1 << 14, g.H * g.W), [&](int64_t nc) {
      const int64_t n = nc / g.C, c = nc % g.C;
      T* img = px + nc * g.H * g.W;
      std::fill(img, img + g.H * g.W, T(0));
      for (int64_t i = 0; i < g.kh; ++i)
        for (int64_t j = 0; j < g.kw; ++j) {
          const T* src = pc + (n * K + (c * g.kh + i) * g.kw + j) * P;
          add_tap_transposed(src, img, g, i, j);
        }
    });
  });
}

void CpuKernels::depthwise_conv(const Tensor& x, const Tensor& w, const Tensor& b, const Tensor& y, const ConvGeom& g) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    const T* pw = ptr<T>(w);
    const T* pb = ptr<T>(b);
    T* py = ptr<T>(y);
    parallel_for_each(nt, g.N * g.C, grain_for(1 << 14, g.Ho * g.Wo * g.kh * g.kw), [&](int64_t nc) {
      const int64_t c = nc % g.C;
      const T* img = px + nc * g.H * g.W;
      const T* wc = pw + c * g.kh * g.kw;
      T* out = py + nc * g.Ho * g.Wo;
      for (int64_t oy = 0; oy < g.Ho; ++oy) {
        T* orow = out + oy * g.Wo;
        const T b0 = pb ? pb[c] : T(0);
        for (int64_t ox = 0; ox < g.Wo; ++ox) orow[ox] = b0;
        // One tap at a time over the output columns whose input column is inside the image:
        // a contiguous multiply-add the compiler vectorises (stride 1).
        for (int64_t i = 0; i < g.kh; ++i) {
          const int64_t yy = oy * g.stride - g.pad + i;
          if (yy < 0 || yy >= g.H) continue;
          const T* irow = img + yy * g.W;
          for (int64_t j = 0; j < g.kw; ++j) {
            const T wv = wc[i * g.kw + j];
            // ox*stride - pad + j in [0, W)
            const int64_t lo = std::max<int64_t>(0, (g.pad - j + g.stride - 1) / g.stride);
            const int64_t last = g.W - 1 + g.pad - j;  // may be negative on tiny images
            const int64_t hi = last < 0 ? 0 : std::min<int64_t>(g.Wo, last / g.stride + 1);
            if (g.stride == 1) {
              const T* src = irow + j - g.pad;
              for (int64_t ox = lo; ox < hi; ++ox) orow[ox] += wv * src[ox];
            } else {
              for (int64_t ox = lo; ox < hi; ++ox) orow[ox] += wv * irow[ox * g.stride - g.pad + j];
            }
          }
        }
        // depthwise_conv2d admits only None, ReLU and HardSwish.
        const T s = T(g.act_scale);
        if (g.act == Activation::ReLU)
          for (int64_t ox = 0; ox < g.Wo; ++ox) orow[ox] = s * std::max(orow[ox], T(0));
        else if (g.act == Activation::HardSwish)
          for (int64_t ox = 0; ox < g.Wo; ++ox) orow[ox] = s * hard_swish_value(orow[ox]);
      }
    });
  });
}

void CpuKernels::depthwise_conv_backward(const Tensor& x, const Tensor& w, const Tensor& gy, const Tensor& gx,
                                         const Tensor& gw, const ConvGeom& g) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    const T* pw = ptr<T>(w);
    const T* pg = ptr<T>(gy);
    T* pdx = ptr<T>(gx);
    T* pdw = ptr<T>(gw);
    // The input gradient scatters each output row back through every tap (the transpose of
    // the forward pass), one contiguous row segment at a time.
    parallel_for_each(nt, g.N * g.C, grain_for(1 << 14, g.Ho * g.Wo * g.kh * g.kw), [&](int64_t nc) {
      const int64_t c = nc % g.C;
      const T* wc = pw + c * g.kh * g.kw;
      const T* go = pg + nc * g.Ho * g.Wo;
      T* dimg = pdx + nc * g.H * g.W;
      std::fill(dimg, dimg + g.H * g.W, T(0));
      for (int64_t i = 0; i < g.kh; ++i)
        for (int64_t j = 0; j < g.kw; ++j) add_tap_transposed(go, dimg, g, i, j, wc[i * g.kw + j]);
    });
    // The weight gradient: per channel and tap, a dot product of output-gradient rows with the
    // input rows that tap reads (bounds hoisted out of the inner loop so it vectorises).
    parallel_for_each(nt, g.C, grain_for(1 << 14, g.N * g.Ho * g.Wo * g.kh * g.kw), [&](int64_t c) {
      for (int64_t i = 0; i < g.kh; ++i)
        for (int64_t j = 0; j < g.kw; ++j) {
          const int64_t lo = std::min(g.Wo, std::max<int64_t>(0, (g.pad - j + g.stride - 1) / g.stride));
          const int64_t last = g.W - 1 + g.pad - j;
          const int64_t hi = std::max(lo, last < 0 ? 0 : std::min<int64_t>(g.Wo, last / g.stride + 1));
          T acc = 0;
          for (int64_t n = 0; n < g.N; ++n) {
            const T* img = px + (n * g.C + c) * g.H * g.W;
            const T* go = pg + (n * g.C + c) * g.Ho * g.Wo;
            for (int64_t oy = 0; oy < g.Ho; ++oy) {
              const int64_t yy = oy * g.stride - g.pad + i;
              if (yy < 0 || yy >= g.H) continue;
              if (hi <= lo) continue;
              // Eigen's dot products are vectorised (a plain loop is not: it may not reorder
              // the float sum).
              const Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>> grow(go + oy * g.Wo + lo, hi - lo);
              const T* irow = img + yy * g.W - g.pad + j + lo * g.stride;
              if (g.stride == 1)
                acc += grow.dot(Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>>(irow, hi - lo));
              else
                acc += grow.dot(Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>, 0, Eigen::InnerStride<>>(
                    irow, hi - lo, Eigen::InnerStride<>(g.stride)));
            }
          }
          pdw[(c * g.kh + i) * g.kw + j] = acc;
        }
    });
  });
}

void CpuKernels::max_pool2x2(const Tensor& x, const Tensor& y, const Tensor& idx, int64_t P, int64_t H, int64_t W) {
  const int nt = threads_of(x);
  const int64_t Ho = H / 2, Wo = W / 2;
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    T* py = ptr<T>(y);
    int32_t* pi = ptr<int32_t>(idx);
    parallel_for(nt, P, grain_for(1 << 15, H * W), [&](int64_t p_begin, int64_t p_end) {
      for (int64_t p = p_begin; p < p_end; ++p)
        for (int64_t oy = 0; oy < Ho; ++oy)
          for (int64_t ox = 0; ox < Wo; ++ox) {
            T best = -std::numeric_limits<T>::infinity();
            int32_t at = 0;
            for (int32_t q = 0; q < 4; ++q) {
              const T v = px[(p * H + 2 * oy + q / 2) * W + 2 * ox + q % 2];
              if (v > best) {
                best = v;
                at = q;
              }
            }
            py[(p * Ho + oy) * Wo + ox] = best;
            pi[(p * Ho + oy) * Wo + ox] = at;
          }
    });
  });
}

void CpuKernels::max_pool2x2_backward(const Tensor& gy, const Tensor& idx, const Tensor& gx, int64_t P, int64_t H,
                                      int64_t W) {
  const int nt = threads_of(gy);
  const int64_t Ho = H / 2, Wo = W / 2;
  real_dispatch(gy, [&](auto tag_) {
    using T = decltype(tag_);
    const T* pg = ptr<T>(gy);
    const int32_t* pi = ptr<int32_t>(idx);
    T* px = ptr<T>(gx);
    parallel_for(nt, P, grain_for(1 << 15, H * W), [&](int64_t p_begin, int64_t p_end) {
      for (int64_t p = p_begin; p < p_end; ++p)
        for (int64_t y = 0; y < H; ++y)
          for (int64_t xx = 0; xx < W; ++xx) {
            const int64_t oy = y / 2, ox = xx / 2;
            T v = 0;
            if (oy < Ho && ox < Wo) {
              const int64_t o = (p * Ho + oy) * Wo + ox;
              if (pi[o] == (y % 2) * 2 + xx % 2) v = pg[o];
            }
            px[(p * H + y) * W + xx] = v;
          }
    });
  });
}

void CpuKernels::upsample2x(const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W, bool half_pixel) {
  const int nt = threads_of(x);
  const int64_t Ho = 2 * H, Wo = 2 * W;
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    T* py = ptr<T>(y);
    parallel_for(nt, P, grain_for(1 << 15, Ho * Wo), [&](int64_t p_begin, int64_t p_end) {
      for (int64_t p = p_begin; p < p_end; ++p)
        for (int64_t oy = 0; oy < Ho; ++oy) {
          int64_t y0, y1;
          double wy;
          upsample_source(oy, H, half_pixel, y0, y1, wy);
          for (int64_t ox = 0; ox < Wo; ++ox) {
            int64_t x0, x1;
            double wx;
            upsample_source(ox, W, half_pixel, x0, x1, wx);
            const T* img = px + p * H * W;
            const T top = img[y0 * W + x0] * T(1 - wx) + img[y0 * W + x1] * T(wx);
            const T bot = img[y1 * W + x0] * T(1 - wx) + img[y1 * W + x1] * T(wx);
            py[(p * Ho + oy) * Wo + ox] = top * T(1 - wy) + bot * T(wy);
          }
        }
    });
  });
}

void CpuKernels::upsample2x_backward(const Tensor& gy, const Tensor& gx, int64_t P, int64_t H, int64_t W,
                                     bool half_pixel) {
  const int nt = threads_of(gy);
  const int64_t Ho = 2 * H, Wo = 2 * W;
  real_dispatch(gy, [&](auto tag_) {
    using T = decltype(tag_);
    const T* pg = ptr<T>(gy);
    T* px = ptr<T>(gx);
    parallel_for(nt, P, grain_for(1 << 15, Ho * Wo), [&](int64_t p_begin, int64_t p_end) {
      for (int64_t p = p_begin; p < p_end; ++p)
        for (int64_t y = 0; y < H; ++y)
          for (int64_t xx = 0; xx < W; ++xx) {
            T acc = 0;
            // Output rows/columns that read input row y / column xx lie within 2 of 2y / 2xx.
            for (int64_t oy = std::max<int64_t>(0, 2 * y - 2); oy <= std::min(Ho - 1, 2 * y + 2); ++oy) {
              int64_t y0, y1;
              double wy;
              upsample_source(oy, H, half_pixel, y0, y1, wy);
              const double fy = (y0 == y ? 1 - wy : 0) + (y1 == y ? wy : 0);
              if (fy == 0) continue;
              for (int64_t ox = std::max<int64_t>(0, 2 * xx - 2); ox <= std::min(Wo - 1, 2 * xx + 2); ++ox) {
                int64_t x0, x1;
                double wx;
                upsample_source(ox, W, half_pixel, x0, x1, wx);
                const double fx = (x0 == xx ? 1 - wx : 0) + (x1 == xx ? wx : 0);
                if (fx == 0) continue;
                acc += T(fy * fx) * pg[(p * Ho + oy) * Wo + ox];
              }
            }
            px[(p * H + y) * W + xx] = acc;
          }
    });
  });
}

void CpuKernels::pad2d(const Tensor& x, const Tensor& y, int64_t P, int64_t H, int64_t W, int64_t Ho, int64_t Wo,
                       int64_t top, int64_t left) {
  const int nt = threads_of(x);
  real_dispatch(x, [&](auto tag_) {
    using T = decltype(tag_);
    const T* px = ptr<T>(x);
    T* py = ptr<T>(y);
    // Output columns [lo, hi) read input columns ox - left inside the image.
    const int64_t lo = std::clamp<int64_t>(left, 0, Wo), hi = std::clamp<int64_t>(W + left, lo, Wo);
    parallel_for(nt, P, grain_for(1 << 15, Ho * Wo), [&](int64_t p_begin, int64_t p_end) {
      for (int64_t p = p_begin; p < p_end; ++p)
        for (int64_t oy = 0; oy < Ho; ++oy) {
          T* row = py + (p * Ho + oy) * Wo;
          const int64_t iy = oy - top;
          if (iy < 0 || iy >= H) {
            std::fill(row, row + Wo, T(0));
            continue;
          }
          const T* src = px + (p * H + iy) * W - left;
          std::fill(row, row + lo, T(0));
          std::copy(src + lo, src + hi, row + lo);
          std::fill(row + hi, row + Wo, T(0));
        }
    });
  });
}

}  // namespace trafficloc::tensor::cpu
