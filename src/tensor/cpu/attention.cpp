// CPU kernels for attention: Eigen per (batch, head), heads in parallel.
#include <Eigen/Core>
#include <cmath>

#include "cpu_kernels.hpp"
#include "host_ptr.hpp"

namespace trafficloc::tensor::cpu {

namespace {
template <class T>
using RowMat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <class T>
using CStrided = Eigen::Map<const RowMat<T>, 0, Eigen::OuterStride<>>;
template <class T>
using Strided = Eigen::Map<RowMat<T>, 0, Eigen::OuterStride<>>;
// Per-thread scratch matrices: the score matrix is reused across calls instead of being
// allocated (and page-faulted in) every time.
template <class T>
RowMat<T>& scratch(int which) {
  thread_local RowMat<T> m[2];
  return m[which];
}
}  // namespace

void CpuKernels::attention_forward(const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& o,
                                   const Tensor& lse, int64_t B, int64_t Lq, int64_t Lk, int64_t H, int64_t D,
                                   float scale) {
  const int nt = threads_of(q);
  real_dispatch(q, [&](auto tag_) {
    using T = decltype(tag_);
    const T* pq = ptr<T>(q);
    const T* pk = ptr<T>(k);
    const T* pv = ptr<T>(v);
    T* po = ptr<T>(o);
    T* pl = ptr<T>(lse);
    const int64_t C = H * D;
    parallel_for(nt, B * H, 1, [&](int64_t bh_begin, int64_t bh_end) {
      for (int64_t bh = bh_begin; bh < bh_end; ++bh) {
        const int64_t b = bh / H, h = bh % H;
        CStrided<T> Q(pq + b * Lq * C + h * D, Lq, D, Eigen::OuterStride<>(C));
        CStrided<T> K(pk + b * Lk * C + h * D, Lk, D, Eigen::OuterStride<>(C));
        CStrided<T> V(pv + b * Lk * C + h * D, Lk, D, Eigen::OuterStride<>(C));
        Strided<T> O(po + b * Lq * C + h * D, Lq, D, Eigen::OuterStride<>(C));
        RowMat<T>& S = scratch<T>(0);
        S.resize(Lq, Lk);
        S.noalias() = Q * K.transpose();
        S *= T(scale);
        T* l = pl + (b * H + h) * Lq;
        for (int64_t i = 0; i < Lq; ++i) {
          const T mx = S.row(i).maxCoeff();
          S.row(i) = (S.row(i).array() - mx).exp().matrix();
          const T s = S.row(i).sum();
          S.row(i) /= s;
          l[i] = mx + std::log(s);
        }
        O.noalias() = S * V;
      }
    });
  });
}

bool CpuKernels::attention_backward(const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& o,
                                    const Tensor& lse, const Tensor& go, const Tensor& glogits,
                                    const std::vector<int>& head_to_logit, const Tensor& gq, const Tensor& gk,
                                    const Tensor& gv, int64_t B, int64_t Lq, int64_t Lk, int64_t H, int64_t D,
                                    float scale) {
  const int nt = threads_of(q);
  int64_t nl = 0;
  for (int p : head_to_logit) nl += p >= 0;
  real_dispatch(q, [&](auto tag_) {
    using T = decltype(tag_);
    const int64_t C = H * D;
    const T* pq = ptr<T>(q);
    const T* pk = ptr<T>(k);
    const T* pv = ptr<T>(v);
    const T* po = ptr<T>(o);
    const T* pgo = ptr<T>(go);
    const T* pl = ptr<T>(lse);
    const T* pgl = ptr<T>(glogits);
    T* pgq = ptr<T>(gq);
    T* pgk = ptr<T>(gk);
    T* pgv = ptr<T>(gv);
    parallel_for(nt, B * H, 1, [&](int64_t bh_begin, int64_t bh_end) {
      for (int64_t bh = bh_begin; bh < bh_end; ++bh) {
        const int64_t b = bh / H, h = bh % H;
        CStrided<T> Q(pq + b * Lq * C + h * D, Lq, D, Eigen::OuterStride<>(C));
        CStrided<T> K(pk + b * Lk * C + h * D, Lk, D, Eigen::OuterStride<>(C));
        CStrided<T> V(pv + b * Lk * C + h * D, Lk, D, Eigen::OuterStride<>(C));
        CStrided<T> O(po + b * Lq * C + h * D, Lq, D, Eigen::OuterStride<>(C));
        CStrided<T> dO(pgo + b * Lq * C + h * D, Lq, D, Eigen::OuterStride<>(C));
        Strided<T> dQ(pgq + b * Lq * C + h * D, Lq, D, Eigen::OuterStride<>(C));
        Strided<T> dK(pgk + b * Lk * C + h * D, Lk, D, Eigen::OuterStride<>(C));
        Strided<T> dV(pgv + b * Lk * C + h * D, Lk, D, Eigen::OuterStride<>(C));
        const T* l = pl + (b * H + h) * Lq;
        // P = exp(scale q k^T - lse), recomputed
        RowMat<T>& P = scratch<T>(0);
        P.resize(Lq, Lk);
        P.noalias() = Q * K.transpose();
        for (int64_t i = 0; i < Lq; ++i) P.row(i) = ((P.row(i).array() * T(scale)) - l[i]).exp().matrix();
        dV.noalias() = P.transpose() * dO;
        RowMat<T>& dS = scratch<T>(1);
        dS.resize(Lq, Lk);
        dS.noalias() = dO * V.transpose();
        const Eigen::Matrix<T, Eigen::Dynamic, 1> rowdot = (dO.array() * O.array()).rowwise().sum();
        for (int64_t i = 0; i < Lq; ++i)
          dS.row(i) = (T(scale) * P.row(i).array() * (dS.row(i).array() - rowdot[i])).matrix();
        if (head_to_logit[h] >= 0) {
          Eigen::Map<const RowMat<T>> G(pgl + (b * nl + head_to_logit[h]) * Lq * Lk, Lq, Lk);
          dS += G;
        }
        dQ.noalias() = dS * K;
        dK.noalias() = dS.transpose() * Q;
      }
    });
  });
  return true;
}

void CpuKernels::attention_probs(const Tensor& s, const Tensor& lse, int64_t H, int64_t Lq, int64_t Lk, float scale) {
  const int nt = threads_of(s);
  real_dispatch(s, [&](auto tag_) {
    using T = decltype(tag_);
    T* ps = ptr<T>(s);
    const T* pl = ptr<T>(lse);
    parallel_for(nt, H * Lq, grain_for(1 << 15, Lk), [&](int64_t r_begin, int64_t r_end) {
      for (int64_t r = r_begin; r < r_end; ++r) {
        T* row = ps + r * Lk;
        for (int64_t j = 0; j < Lk; ++j) row[j] = std::exp(T(scale) * row[j] - pl[r]);
      }
    });
  });
}

void CpuKernels::attention_dscores(const Tensor& p, const Tensor& dp, const Tensor& o, const Tensor& go, int64_t H,
                                   int64_t Lq, int64_t Lk, int64_t D, float scale) {
  const int nt = threads_of(p);
  real_dispatch(p, [&](auto tag_) {
    using T = decltype(tag_);
    const T* pp = ptr<T>(p);
    T* pd = ptr<T>(dp);
    const T* po = ptr<T>(o);
    const T* pg = ptr<T>(go);
    const int64_t C = H * D;
    parallel_for(nt, H * Lq, grain_for(1 << 15, Lk), [&](int64_t r_begin, int64_t r_end) {
      for (int64_t r = r_begin; r < r_end; ++r) {
        const int64_t h = r / Lq, i = r % Lq;
        T dot = 0;
        for (int64_t d = 0; d < D; ++d) dot += po[i * C + h * D + d] * pg[i * C + h * D + d];
        for (int64_t j = 0; j < Lk; ++j) pd[r * Lk + j] = T(scale) * pp[r * Lk + j] * (pd[r * Lk + j] - dot);
      }
    });
  });
}

}  // namespace trafficloc::tensor::cpu
