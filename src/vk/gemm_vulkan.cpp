// GEMM on Vulkan: packs operands that are not already in the kernel's layout, then runs the
// register-blocked kernel (texel-buffer or storage-buffer loads). See shaders/common/linalg_gemm.glsl.
#include <bit>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "trafficloc/core/error.hpp"
#include "trafficloc/vk/shader_registry.hpp"
#include "trafficloc/vk/vulkan_backend.hpp"

namespace trafficloc::vk {

namespace {

// Tile of one invocation: TM rows x 4*TN4 columns; LANES invocations along N per workgroup;
// KU texel steps of K per loop iteration. 16 x 8 outputs per invocation measured best on
// lavapipe (llvmpipe runs the 8 lanes as one 256-bit SIMD thread). TRAFFICLOC_GEMM_TILE=
// "lanes,tm,tn4,ku" overrides it, for tuning on other devices.
struct Tile {
  uint32_t lanes = 8, tm = 16, tn4 = 2, ku = 2;
};

Tile gemm_tile() {
  Tile t;
  if (const char* e = std::getenv("TRAFFICLOC_GEMM_TILE")) {
    Tile o;
    if (std::sscanf(e, "%u,%u,%u,%u", &o.lanes, &o.tm, &o.tn4, &o.ku) == 4 && o.lanes && o.tm && o.tn4 && o.ku &&
        o.lanes <= 1024 && o.tm <= 64 && o.tn4 <= 16 && o.ku <= 16)
      t = o;
    else
      throw Error(std::string("TRAFFICLOC_GEMM_TILE must be 'lanes,tm,tn4,ku' (e.g. 8,16,2,2), got '") + e + "'");
  }
  return t;
}

struct GemmPush {
  int32_t M, N, K4, N4;
  int32_t lda4, ldb4, ldc;
  int32_t offA4, offB4, offC, offBias;
  int32_t strideA4, strideB4, strideC, strideBias;
  float alpha, beta;  // the bias mode and activation are specialization constants
};
static_assert(sizeof(GemmPush) <= 128);

struct PackPush {
  int32_t rows_out, cols4_out, rows_in, cols_in;
  int32_t row_stride, col_stride, offset, in_batch;
  int32_t out_batch4;
};

int64_t ceil_div(int64_t a, int64_t b) { return (a + b - 1) / b; }

// An operand as the kernel reads it: a buffer slice at an aligned offset plus a texel offset.
struct Operand {
  BufferSlice slice;
  BufferPtr keep;  // packed copy, when one was made
  int32_t offset4 = 0, ld4 = 0, stride4 = 0;
};

}  // namespace

GemmVariant VulkanBackend::gemm_variant() const {
  if (gemm_variant_ != GemmVariant::Auto) return gemm_variant_;
  // The texel variant needs operand views of up to maxTexelBufferElements texels; embedded GPUs
  // with 64K-element limits get the storage variant.
  return context_->device().max_texel_buffer_elements >= (1u << 24) ? GemmVariant::Texel : GemmVariant::Storage;
}

void VulkanBackend::gemm(const GemmDesc& d, const BufferSlice& a, const BufferSlice& b, const BufferSlice& c,
                         const BufferSlice& bias) {
  check_gemm_operands(d, a, b, c, bias);
  TL_CHECK(d.c_extent() < (int64_t(1) << 31) && d.a_extent() < (int64_t(1) << 31) && d.b_extent() < (int64_t(1) << 31),
           "gemm: operands over 2^31 elements are not supported on Vulkan");
  if (d.M == 0 || d.N == 0) return;

  Context& ctx = *context_;
  // fp16 storage: every operand and C in halves, texels of 4 halves, the ".f16" shader builds.
  const std::size_t elem = d.element_bytes(), texel_bytes = 4 * elem;
  const int64_t K4 = ceil_div(d.K, 4), N4 = ceil_div(d.N, 4);
  const std::size_t align = std::max<std::size_t>(
      {ctx.device().min_storage_buffer_offset_alignment, ctx.device().min_texel_buffer_offset_alignment, 16});

  // Rebases a slice to an aligned offset; returns the remainder in elements.
  auto rebase = [&](const BufferSlice& s, int64_t& rem_elements) {
    BufferSlice r = s;
    r.offset = s.offset / align * align;
    rem_elements = int64_t((s.offset - r.offset) / elem);
    return r;
  };

  auto pack = [&](const BufferSlice& src, int64_t rows_out, int64_t cols4_out, int64_t rows_in, int64_t cols_in,
                  int64_t row_stride, int64_t col_stride, int64_t batch_stride) {
    Operand op;
    const int64_t per_batch4 = rows_out * cols4_out;
    op.keep = allocate(std::size_t(per_batch4 * d.batch) * texel_bytes);
    op.slice = BufferSlice(op.keep);
    op.ld4 = int32_t(cols4_out);
    op.stride4 = int32_t(per_batch4);
    int64_t rem = 0;
    BufferSlice base = rebase(src, rem);
    PackPush pp{int32_t(rows_out), int32_t(cols4_out), int32_t(rows_in), int32_t(cols_in), int32_t(row_stride),
                int32_t(col_stride), int32_t(rem), int32_t(batch_stride), int32_t(per_batch4)};
    const int64_t groups = std::min<int64_t>(ceil_div(per_batch4, 64), int64_t(ctx.device().max_workgroup_count[0]));
    ctx.dispatch({shader_build("linalg/gemm_pack", d.fp16_storage)}, {in(base), out(op.slice)}, pp, uint32_t(groups),
                 uint32_t(d.batch));
    return op;
  };

  // An operand is used in place when its rows are texel-aligned runs of the packed row length
  // (and, for B, K needs no zero rows of padding); otherwise it is packed first.
  auto operand = [&](const BufferSlice& src, bool in_place_ok, int64_t ld, int64_t batch_stride, int64_t rows_out,
                     int64_t cols4_out, int64_t rows, int64_t cols, bool transposed) {
    int64_t rem = 0;
    BufferSlice base = rebase(src, rem);
    if (in_place_ok && !transposed && ld % 4 == 0 && rem % 4 == 0 && batch_stride % 4 == 0) {
      Operand op;
      op.slice = base;
      op.offset4 = int32_t(rem / 4);
      op.ld4 = int32_t(ld / 4);
      op.stride4 = int32_t(batch_stride / 4);
      return op;
    }
    return transposed ? pack(src, rows_out, cols4_out, rows, cols, 1, ld, batch_stride)
                      : pack(src, rows_out, cols4_out, rows, cols, ld, 1, batch_stride);
  };
  Operand A = operand(a, d.K % 4 == 0, d.lda_or_dense(), d.stride_a, d.M, K4, d.M, d.K, d.trans_a);
  Operand B = operand(b, d.K % 4 == 0 && d.N % 4 == 0, d.ldb_or_dense(), d.stride_b, 4 * K4, N4, d.K, d.N, d.trans_b);

  int64_t c_rem = 0, bias_rem = 0;
  BufferSlice c_base = rebase(c, c_rem);
  // The bindings reach from their aligned offsets through the last element read or written;
  // a device whose storage-buffer range is shorter cannot run this GEMM in one dispatch.
  auto packed_bytes = [&](const Operand& op, int64_t rows) {
    return uint64_t(texel_bytes) * uint64_t(op.offset4 + (d.batch - 1) * int64_t(op.stride4) + rows * op.ld4);
  };
  const uint64_t range = ctx.device().max_storage_buffer_range;
  const uint64_t need =
      std::max({packed_bytes(A, d.M), packed_bytes(B, 4 * K4), uint64_t(elem * (c_rem + d.c_extent()))});
  if (need > range)
    throw VulkanError("gemm " + std::to_string(d.M) + "x" + std::to_string(d.N) + "x" + std::to_string(d.K) +
                      ": an operand spans " + std::to_string(need >> 20) +
                      " MiB, above the device's storage-buffer range of " + std::to_string(range >> 20) + " MiB" +
                      (ctx.device().profile.empty() ? "" : " (device profile " + ctx.device().profile + ")"));
  BufferSlice bias_base = d.bias != BiasMode::None ? rebase(bias, bias_rem) : c_base;
  GemmPush push{int32_t(d.M), int32_t(d.N), int32_t(K4), int32_t(N4), A.ld4, B.ld4, int32_t(d.ldc_or_dense()),
                A.offset4, B.offset4, int32_t(c_rem), int32_t(bias_rem), A.stride4, B.stride4,
                int32_t(d.stride_c), int32_t(d.stride_bias), d.alpha, d.beta};
  if (d.K == 0) push.K4 = 0;

  if (d.K == 0) {
    // Nothing to read from A and B; bind a small placeholder so the descriptors stay valid.
    if (!scratch_) scratch_ = allocate(64);
    A.slice = B.slice = BufferSlice(scratch_);
  }
  const bool texel = gemm_variant() == GemmVariant::Texel;
  const BindAs as = !texel           ? BindAs::StorageBuffer
                    : d.fp16_storage ? BindAs::UniformTexelRGBA16F
                                     : BindAs::UniformTexelRGBA32F;
  const Tile tile = gemm_tile();
  const Binding bindings[] = {
      {A.slice, 0, Access::Read, as},
      {B.slice, 0, Access::Read, as},
      {c_base, 0, d.beta != 0.f ? Access::ReadWrite : Access::Write, BindAs::StorageBuffer},
      {bias_base, 0, Access::Read, BindAs::StorageBuffer},
  };
  const Kernel kernel{shader_build(texel ? "linalg/gemm_texel" : "linalg/gemm_storage", d.fp16_storage),
                      {tile.lanes, tile.tm, tile.tn4, tile.ku, std::bit_cast<uint32_t>(d.act_scale), uint32_t(d.act),
                       uint32_t(d.bias), d.beta != 0.f ? 1u : 0u}};
  const uint32_t gx = uint32_t(ceil_div(N4, tile.lanes * tile.tn4)), gy = uint32_t(ceil_div(d.M, tile.tm));
  ctx.dispatch(kernel, bindings, &push, sizeof push, gx, gy, uint32_t(d.batch));
}

}  // namespace trafficloc::vk
