// Multi-head attention: fused forward kernel; backward recomputes the probabilities and runs
// the four products through the backend GEMM.
#include <cmath>

#include "kernels.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/tensor/attention.hpp"
#include "trafficloc/tensor/autograd.hpp"
#include "trafficloc/tensor/flop_count.hpp"

namespace trafficloc::tensor {

using namespace detail;

namespace {

// A flat view of t starting `offset` elements in (to the end), for strided GEMM operands.
Tensor from(const Tensor& t, int64_t offset) {
  return t.view({t.numel()}).rows(offset, t.numel());
}

struct Dims {
  int64_t B, Lq, Lk, H, D, C;
};

// Per head h of batch b: logits[b, p] = q_bh k_bh^T (unscaled).
void head_logits(const Tensor& q, const Tensor& k, const Dims& d, int64_t b, int64_t h,
                 const Tensor& out) {
  GemmDesc g;
  g.M = d.Lq;
  g.N = d.Lk;
  g.K = d.D;
  g.trans_b = true;
  g.lda = d.C;
  g.ldb = d.C;
  gemm(g, from(q, b * d.Lq * d.C + h * d.D), from(k, b * d.Lk * d.C + h * d.D), out);
}

std::vector<Tensor> attention_backward(const Tensor& q, const Tensor& k, const Tensor& v,
                                       const Tensor& o, const Tensor& lse, const Dims& d,
                                       const std::vector<int>& logit_heads, const Tensor& go,
                                       const Tensor& glogits) {
  Kernels& kn = kernels_for(q);
  const float scale = 1.f / std::sqrt(float(d.D));
  Tensor gq = empty_like(q), gk = empty_like(k), gv = empty_like(v);
  std::vector<int> head_to_logit(static_cast<std::size_t>(d.H), -1);
  for (std::size_t p = 0; p < logit_heads.size(); ++p) head_to_logit[logit_heads[p]] = static_cast<int>(p);
  if (kn.attention_backward(q, k, v, o, lse, go, glogits.defined() ? glogits : go, head_to_logit, gq, gk, gv,
                            d.B, d.Lq, d.Lk, d.H, d.D, scale))
    return {gq, gk, gv};
  const int64_t LL = d.Lq * d.Lk;
  Tensor s = empty_like(q, {d.H, d.Lq, d.Lk}, q.dtype());
  Tensor dp = empty_like(q, {d.H, d.Lq, d.Lk}, q.dtype());
  for (int64_t b = 0; b < d.B; ++b) {
    const int64_t qo = b * d.Lq * d.C, ko = b * d.Lk * d.C;
    // S = q k^T for all heads (batched: heads are D apart in the interleaved layout).
    GemmDesc g;
    g.M = d.Lq; g.N = d.Lk; g.K = d.D; g.trans_b = true; g.lda = d.C; g.ldb = d.C;
    g.batch = d.H; g.stride_a = d.D; g.stride_b = d.D; g.stride_c = LL;
    gemm(g, from(q, qo), from(k, ko), s);
    kn.attention_probs(s, from(lse, b * d.H * d.Lq), d.H, d.Lq, d.Lk, scale);
    // dP = dO v^T
    GemmDesc gd = g;
    gemm(gd, from(go, qo), from(v, ko), dp);
    kn.attention_dscores(s, dp, from(o, qo).rows(0, d.Lq * d.C), from(go, qo).rows(0, d.Lq * d.C),
                         d.H, d.Lq, d.Lk, d.D, scale);
    for (std::size_t p = 0; p < logit_heads.size(); ++p) {
      const int64_t h = logit_heads[p];
      Tensor dst = from(dp, h * LL).rows(0, LL);
      kn.binary(BinaryOp::Add, dst, from(glogits, (b * int64_t(logit_heads.size()) + p) * LL).rows(0, LL), dst);
    }
    // Outputs interleave heads by columns, so one GEMM per head.
    for (int64_t h = 0; h < d.H; ++h) {
      const Tensor ph = from(s, h * LL), dsh = from(dp, h * LL);
      GemmDesc gvd;  // dV_h = P_h^T dO_h
      gvd.M = d.Lk; gvd.N = d.D; gvd.K = d.Lq; gvd.trans_a = true;
      gvd.lda = d.Lk; gvd.ldb = d.C; gvd.ldc = d.C;
      gemm(gvd, ph, from(go, qo + h * d.D), from(gv, ko + h * d.D));
      GemmDesc gqd;  // dQ_h = dS_h K_h
      gqd.M = d.Lq; gqd.N = d.D; gqd.K = d.Lk; gqd.lda = d.Lk; gqd.ldb = d.C; gqd.ldc = d.C;
      gemm(gqd, dsh, from(k, ko + h * d.D), from(gq, qo + h * d.D));
      GemmDesc gkd;  // dK_h = dS_h^T Q_h
      gkd.M = d.Lk; gkd.N = d.D; gkd.K = d.Lq; gkd.trans_a = true;
      gkd.lda = d.Lk; gkd.ldb = d.C; gkd.ldc = d.C;
      gemm(gkd, dsh, from(q, qo + h * d.D), from(gk, ko + h * d.D));
    }
  }
  return {gq, gk, gv};
}

}  // namespace

AttentionResult attention(const Tensor& q, const Tensor& k, const Tensor& v, int heads,
                          const std::vector<int>& logit_heads) {
  for (const Tensor* t : {&q, &k, &v}) {
    check_real(*t, "attention");
    check_same_backend(q, *t, "attention");
    TL_CHECK(t->dtype() == q.dtype(), "attention: mixed dtypes");
    TL_CHECK(t->rank() == 3, "attention: q, k, v must be (B, L, H*D), got " << to_string(t->shape()));
  }
  TL_CHECK(heads >= 1 && q.dim(2) % heads == 0 && q.dim(2) > 0,
           "attention: " << q.dim(2) << " channels do not split into " << heads << " heads");
  TL_CHECK(k.shape() == v.shape() && k.dim(0) == q.dim(0) && k.dim(2) == q.dim(2),
           "attention: k " << to_string(k.shape()) << " and v " << to_string(v.shape())
                           << " do not fit q " << to_string(q.shape()));
  TL_CHECK(k.dim(1) >= 1, "attention: needs at least one key");
  for (std::size_t i = 0; i < logit_heads.size(); ++i) {
    TL_CHECK(0 <= logit_heads[i] && logit_heads[i] < heads, "attention: logit head " << logit_heads[i] << " out of range");
    for (std::size_t j = 0; j < i; ++j)
      TL_CHECK(logit_heads[i] != logit_heads[j], "attention: logit head " << logit_heads[i] << " asked for twice");
  }
  const Dims d{q.dim(0), q.dim(1), k.dim(1), heads, q.dim(2) / heads, q.dim(2)};
  const float scale = 1.f / std::sqrt(float(d.D));
  Tensor o = empty_like(q);
  Tensor lse = empty_like(q, {d.B, d.H, d.Lq}, q.dtype());
  AttentionResult r;
  if (d.B > 0 && d.Lq > 0) kernels_for(q).attention_forward(q, k, v, o, lse, d.B, d.Lq, d.Lk, d.H, d.D, scale);
  FlopCount::add(4.0 * double(d.B) * double(d.H) * double(d.Lq) * double(d.Lk) * double(d.D));  // q.k and p.v
  r.out = o;
  const int64_t nl = static_cast<int64_t>(logit_heads.size());
  if (nl) {
    r.logits = empty_like(q, {d.B, nl, d.Lq, d.Lk}, q.dtype());
    for (int64_t b = 0; b < d.B; ++b)
      for (int64_t p = 0; p < nl; ++p)
        head_logits(q, k, d, b, logit_heads[p], from(r.logits, (b * nl + p) * d.Lq * d.Lk));
  }
  if (should_record({&q, &k, &v})) {
    std::vector<Tensor*> outs{&r.out};
    if (nl) outs.push_back(&r.logits);
    record("attention", {q, k, v}, outs,
           [q, k, v, o = o.detach(), lse, d, logit_heads](const std::vector<Tensor>& g) {
             return attention_backward(q, k, v, o, lse, d, logit_heads, g[0],
                                       g.size() > 1 ? g[1] : Tensor());
           });
  }
  return r;
}

}  // namespace trafficloc::tensor
