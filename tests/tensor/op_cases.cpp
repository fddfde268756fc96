#include "op_cases.hpp"

namespace trafficloc::tensor::testing {

namespace {
using Ts = std::vector<Tensor>;
OpCase unary(std::string name, Tensor (*f)(const Tensor&), double scale = 2.0) {
  return {name, {{3, 11}}, [f](const Ts& x) { return Ts{f(x[0])}; }, scale};
}
OpCase with_offset(OpCase c, double offset) {
  c.input_offset = offset;
  return c;
}
// An i32 mask on the inputs' backend.
Tensor mask_like(const Tensor& like, Shape shape, std::vector<int32_t> m) {
  return Tensor::from_host(like.backend(), std::move(shape), std::span<const int32_t>(m));
}
}  // namespace

std::vector<OpCase> op_cases() {
  std::vector<OpCase> c;
  c.push_back({"add", {{3, 5}, {3, 5}}, [](const Ts& x) { return Ts{add(x[0], x[1])}; }});
  c.push_back({"add_broadcast", {{2, 3, 7}, {7}}, [](const Ts& x) { return Ts{add(x[0], x[1])}; }});
  c.push_back({"sub_broadcast", {{2, 3, 5}, {3, 5}}, [](const Ts& x) { return Ts{sub(x[0], x[1])}; }});
  c.push_back({"mul", {{1, 13}, {1, 13}}, [](const Ts& x) { return Ts{mul(x[0], x[1])}; }});
  c.push_back({"mul_broadcast", {{3, 7}, {7}}, [](const Ts& x) { return Ts{mul(x[0], x[1])}; }});
  c.push_back({"scale", {{3, 11}}, [](const Ts& x) { return Ts{scale(x[0], -1.7f)}; }});
  // Sizes that are multiples of 4: the Vulkan kernels' vec4 variants.
  c.push_back({"add_vec4", {{4, 6}, {4, 6}}, [](const Ts& x) { return Ts{add(x[0], x[1])}; }});
  c.push_back({"mul_broadcast_vec4", {{3, 8}, {8}}, [](const Ts& x) { return Ts{mul(x[0], x[1])}; }});
  c.push_back({"gelu_vec4", {{4, 6}}, [](const Ts& x) { return Ts{gelu(x[0])}; }, 3.0});
  c.push_back(unary("relu", [](const Tensor& t) { return relu(t); }));
  c.push_back(unary("leaky_relu", [](const Tensor& t) { return leaky_relu(t, 0.2f); }));
  c.push_back(unary("gelu", [](const Tensor& t) { return gelu(t); }, 3.0));
  c.push_back(unary("sigmoid", [](const Tensor& t) { return sigmoid(t); }, 4.0));
  c.push_back(unary("hard_swish", [](const Tensor& t) { return hard_swish(t); }, 5.0));
  c.push_back(unary("hard_sigmoid", [](const Tensor& t) { return hard_sigmoid(t); }, 5.0));
  c.push_back(unary("exp", [](const Tensor& t) { return exp(t); }, 2.0));
  c.push_back(with_offset(unary("log", [](const Tensor& t) { return log(t); }, 1.5), 2.0));  // (0.5, 3.5)
  // Numerators and denominators in (0.5, 2.5).
  c.push_back(with_offset({"div", {{3, 5}, {3, 5}}, [](const Ts& x) { return Ts{div(x[0], x[1])}; }}, 1.5));
  c.push_back(with_offset({"div_broadcast", {{2, 3, 5}, {5}}, [](const Ts& x) { return Ts{div(x[0], x[1])}; }}, 1.5));
  c.push_back(with_offset({"div_broadcast_2d", {{2, 3, 5}, {3, 5}}, [](const Ts& x) { return Ts{div(x[0], x[1])}; }}, 1.5));
  c.push_back({"sum_axis0", {{3, 4, 5}}, [](const Ts& x) { return Ts{sum(x[0], 0)}; }});
  c.push_back({"sum_axis2", {{3, 4, 5}}, [](const Ts& x) { return Ts{sum(x[0], -1)}; }});
  c.push_back({"mean_axis1", {{3, 4, 5}}, [](const Ts& x) { return Ts{mean(x[0], 1)}; }});
  c.push_back({"max_axis1", {{3, 7, 2}}, [](const Ts& x) { return Ts{max(x[0], 1).values}; }});
  // Masks with rows that keep nothing (0 out, no gradient) and rows that keep one element.
  c.push_back({"masked_sum_broadcast", {{3, 5, 4}}, [](const Ts& x) {
                 return Ts{masked_sum(x[0], mask_like(x[0], {3, 5}, {1, 0, 1, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0}), 1)};
               }});
  c.push_back({"masked_mean_elementwise", {{2, 4, 3}}, [](const Ts& x) {
                 return Ts{masked_mean(x[0], mask_like(x[0], {2, 4, 3}, {1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0,
                                                                        0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0}), 1)};
               }});
  c.push_back({"masked_mean_axis0", {{5, 3}}, [](const Ts& x) {
                 return Ts{masked_mean(x[0], mask_like(x[0], {5}, {0, 1, 1, 0, 1}), 0)};
               }});
  c.push_back({"masked_max_broadcast", {{3, 6, 2}}, [](const Ts& x) {
                 return Ts{masked_max(x[0], mask_like(x[0], {3, 6}, {0, 1, 1, 0, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1}), 1).values};
               }});
  c.push_back({"masked_max_last_axis", {{4, 5}}, [](const Ts& x) {
                 return Ts{masked_max(x[0], mask_like(x[0], {4, 5}, {1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 1}), -1).values};
               }});
  c.push_back({"softmax", {{4, 13}}, [](const Ts& x) { return Ts{softmax(x[0])}; }, 3.0});
  c.push_back({"softmax_1", {{3, 1}}, [](const Ts& x) { return Ts{softmax(x[0])}; }});
  c.push_back({"log_softmax", {{3, 1, 7}}, [](const Ts& x) { return Ts{log_softmax(x[0])}; }, 3.0});
  c.push_back({"layer_norm", {{5, 9}, {9}, {9}},
               [](const Ts& x) { return Ts{layer_norm(x[0], x[1], x[2])}; }});
  c.push_back({"l2_normalize_axis1", {{3, 5, 4}}, [](const Ts& x) { return Ts{l2_normalize(x[0], 1)}; }});
  c.push_back({"l2_normalize_axis0", {{6, 7}}, [](const Ts& x) { return Ts{l2_normalize(x[0], 0)}; }});
  c.push_back({"matmul", {{5, 7}, {7, 3}}, [](const Ts& x) { return Ts{matmul(x[0], x[1])}; }});
  c.push_back({"matmul_ta", {{7, 5}, {7, 3}}, [](const Ts& x) { return Ts{matmul(x[0], x[1], true)}; }});
  c.push_back({"matmul_tb", {{5, 7}, {1, 7}}, [](const Ts& x) { return Ts{matmul(x[0], x[1], false, true)}; }});
  c.push_back({"matmul_tab", {{7, 5}, {3, 7}}, [](const Ts& x) { return Ts{matmul(x[0], x[1], true, true)}; }});
  c.push_back({"matmul_batched_shared_b", {{2, 5, 7}, {7, 3}}, [](const Ts& x) { return Ts{matmul(x[0], x[1])}; }});
  c.push_back({"matmul_batched", {{2, 5, 7}, {2, 3, 7}}, [](const Ts& x) { return Ts{matmul(x[0], x[1], false, true)}; }});
  c.push_back({"matmul_shared_a", {{7, 5}, {3, 7, 2}}, [](const Ts& x) { return Ts{matmul(x[0], x[1], true)}; }});
  c.push_back({"linear", {{2, 3, 7}, {5, 7}, {5}}, [](const Ts& x) { return Ts{linear(x[0], x[1], x[2])}; }});
  c.push_back({"linear_nobias", {{1, 7}, {5, 7}}, [](const Ts& x) { return Ts{linear(x[0], x[1])}; }});
  c.push_back({"attention", {{2, 5, 6}, {2, 7, 6}, {2, 7, 6}},
               [](const Ts& x) { return Ts{attention(x[0], x[1], x[2], 2).out}; }, 1.5, 5e-5});
  // Head dimension 4: the texel-buffer variant of the fused kernel on Vulkan (3 above: storage).
  c.push_back({"attention_d4", {{2, 9, 8}, {2, 17, 8}, {2, 17, 8}},
               [](const Ts& x) { return Ts{attention(x[0], x[1], x[2], 2).out}; }, 1.5, 5e-5});
  c.push_back({"attention_logits_d4", {{2, 11, 12}, {2, 6, 12}, {2, 6, 12}},
               [](const Ts& x) {
                 AttentionResult r = attention(x[0], x[1], x[2], 3, {2, 0});
                 return Ts{r.out, r.logits};
               }, 1.5, 5e-5});
  c.push_back({"attention_logits", {{1, 3, 6}, {1, 1, 6}, {1, 1, 6}},
               [](const Ts& x) {
                 AttentionResult r = attention(x[0], x[1], x[2], 2, {1});
                 return Ts{r.out, r.logits};
               }, 1.5, 5e-5});
  c.push_back({"attention_logits_2", {{2, 4, 6}, {2, 5, 6}, {2, 5, 6}},
               [](const Ts& x) {
                 AttentionResult r = attention(x[0], x[1], x[2], 2, {1, 0});
                 return Ts{r.out, r.logits};
               }, 1.5, 5e-5});
  c.push_back({"conv2d_pad1", {{2, 3, 6, 5}, {4, 3, 3, 3}, {4}},
               [](const Ts& x) { return Ts{conv2d(x[0], x[1], x[2], 1, 1)}; }});
  c.push_back({"conv2d_stride2", {{1, 2, 7, 6}, {3, 2, 2, 3}, {3}},
               [](const Ts& x) { return Ts{conv2d(x[0], x[1], x[2], 2, 0)}; }});
  // More output channels and pixels than one implicit-GEMM tile, K = 45 (not a multiple of 4).
  c.push_back({"conv2d_tiles", {{2, 5, 13, 11}, {20, 5, 3, 3}},
               [](const Ts& x) { return Ts{conv2d(x[0], x[1], Tensor(), 1, 1)}; }});
  // 1x1, stride 1, no padding: the GEMM runs on the input itself (no im2col copy, no col2im).
  c.push_back({"conv2d_pointwise", {{2, 5, 4, 3}, {6, 5, 1, 1}, {6}},
               [](const Ts& x) { return Ts{conv2d(x[0], x[1], x[2], 1, 0)}; }});
  c.push_back({"conv2d_pointwise_stride2", {{1, 3, 5, 4}, {2, 3, 1, 1}},
               [](const Ts& x) { return Ts{conv2d(x[0], x[1], Tensor(), 2, 0)}; }});
  c.push_back({"depthwise_pad1", {{2, 3, 7, 6}, {3, 1, 3, 3}, {3}},
               [](const Ts& x) { return Ts{depthwise_conv2d(x[0], x[1], x[2], 1, 1)}; }});
  c.push_back({"depthwise_stride2", {{1, 2, 7, 5}, {2, 1, 3, 3}},
               [](const Ts& x) { return Ts{depthwise_conv2d(x[0], x[1], Tensor(), 2, 1)}; }});
  // 5x5 taps (MobileNetV3's), output widths that are not a multiple of the shader's column block,
  // and a stride as large as the kernel (no rows shared between output rows).
  c.push_back({"depthwise_5x5_pad2", {{1, 2, 6, 9}, {2, 1, 5, 5}, {2}},
               [](const Ts& x) { return Ts{depthwise_conv2d(x[0], x[1], x[2], 1, 2)}; }});
  c.push_back({"depthwise_5x5_stride2", {{1, 2, 9, 13}, {2, 1, 5, 5}},
               [](const Ts& x) { return Ts{depthwise_conv2d(x[0], x[1], Tensor(), 2, 2)}; }});
  c.push_back({"depthwise_stride3", {{1, 2, 7, 11}, {2, 1, 2, 2}},
               [](const Ts& x) { return Ts{depthwise_conv2d(x[0], x[1], Tensor(), 3, 0)}; }});
  c.push_back({"max_pool2x2", {{2, 3, 5, 6}}, [](const Ts& x) { return Ts{max_pool2x2(x[0])}; }});
  c.push_back({"global_avg_pool", {{2, 3, 4, 5}}, [](const Ts& x) { return Ts{global_avg_pool(x[0])}; }});
  c.push_back({"upsample_bilinear2x", {{2, 2, 3, 4}}, [](const Ts& x) { return Ts{upsample_bilinear2x(x[0])}; }});
  c.push_back({"upsample_bilinear2x_1", {{1, 1, 1, 3}}, [](const Ts& x) { return Ts{upsample_bilinear2x(x[0])}; }});
  c.push_back({"upsample_bilinear2x_asymmetric", {{2, 2, 3, 4}},
               [](const Ts& x) { return Ts{upsample_bilinear2x_asymmetric(x[0])}; }});
  c.push_back({"upsample_bilinear2x_asymmetric_1", {{1, 1, 1, 3}},
               [](const Ts& x) { return Ts{upsample_bilinear2x_asymmetric(x[0])}; }});
  c.push_back({"pad2d", {{2, 3, 4, 5}}, [](const Ts& x) { return Ts{pad2d(x[0], 1, 0, 2, 1)}; }});
  // TF 'SAME' stride 2 on an even size: pad 0 before and 1 after, then a 3x3 convolution.
  c.push_back({"pad2d_conv_stride2", {{1, 2, 6, 4}, {3, 2, 3, 3}},
               [](const Ts& x) { return Ts{conv2d(pad2d(x[0], 0, 1, 0, 1), x[1], Tensor(), 2, 0)}; }});
  // The same without the copy: the convolutions pad after the input themselves.
  c.push_back({"conv2d_extra_padding", {{1, 2, 6, 4}, {3, 2, 3, 3}, {3}},
               [](const Ts& x) { return Ts{conv2d(x[0], x[1], x[2], 2, ConvPadding(0, 1, 1))}; }});
  c.push_back({"depthwise_5x5_extra_padding", {{1, 2, 8, 10}, {2, 1, 5, 5}, {2}},
               [](const Ts& x) { return Ts{depthwise_conv2d(x[0], x[1], x[2], 2, ConvPadding(1, 1, 1))}; }});
  c.push_back({"concat_channels", {{2, 3, 4, 5}, {2, 2, 4, 5}, {2, 1, 4, 5}},
               [](const Ts& x) { return Ts{concat_channels({x[0], x[1], x[2]})}; }});
  c.push_back({"concat_axis0", {{2, 3}, {1, 3}, {4, 3}},
               [](const Ts& x) { return Ts{concat({x[0], x[1], x[2]}, 0)}; }});
  c.push_back({"concat_last_axis", {{2, 3, 2}, {2, 3, 1}}, [](const Ts& x) { return Ts{concat({x[0], x[1]}, -1)}; }});
  c.push_back({"concat_axis2_with_empty", {{2, 3, 1, 2}, {2, 3, 0, 2}, {2, 3, 2, 2}},
               [](const Ts& x) { return Ts{concat({x[0], x[1], x[2]}, 2)}; }});
  c.push_back({"transpose_2d", {{3, 4}}, [](const Ts& x) { return Ts{transpose(x[0], 0, 1)}; }});
  c.push_back({"transpose_3d_outer", {{2, 3, 4}}, [](const Ts& x) { return Ts{transpose(x[0], 0, 2)}; }});
  c.push_back({"transpose_last_two", {{2, 3, 4, 5}}, [](const Ts& x) { return Ts{transpose(x[0], -1, -2)}; }});
  c.push_back({"permute_4d", {{2, 3, 4, 5}}, [](const Ts& x) { return Ts{permute(x[0], {2, 0, 3, 1})}; }});
  // Axes 2,3 and 0,1 stay adjacent: merged into one 2-D transpose.
  c.push_back({"permute_merged_axes", {{2, 3, 4, 5}}, [](const Ts& x) { return Ts{permute(x[0], {2, 3, 0, 1})}; }});
  // Size-1 axes only move: the element order is unchanged (a copy).
  c.push_back({"transpose_size1_axes", {{1, 4, 1, 3}}, [](const Ts& x) { return Ts{transpose(x[0], 0, 2)}; }});
  c.push_back({"permute_rank6", {{2, 1, 3, 2, 2, 3}}, [](const Ts& x) { return Ts{permute(x[0], {5, 3, 1, 0, 4, 2})}; }});
  c.push_back({"gather_rows", {{7, 5}}, [](const Ts& x) {
                 const std::vector<int32_t> idx{3, 0, 3, 6, 1, 3};
                 return Ts{gather_rows(x[0], idx)};
               }});
  c.push_back({"gather_rows_vec4", {{7, 8}}, [](const Ts& x) {
                 const std::vector<int32_t> idx{6, 0, 2, 2, 5};
                 return Ts{gather_rows(x[0], idx)};
               }});
  c.push_back({"scatter_max_odd_channels", {{9, 3}}, [](const Ts& x) {
                 const std::vector<int32_t> g{0, 2, 2, -1, 0, 1, 2, 0, 1};
                 return Ts{scatter_rows(x[0], g, 4, ScatterMode::Max)};
               }});
  c.push_back({"scatter_max", {{9, 4}}, [](const Ts& x) {
                 const std::vector<int32_t> g{0, 2, 2, -1, 0, 1, 2, 0, 1};
                 return Ts{scatter_rows(x[0], g, 4, ScatterMode::Max)};
               }});
  c.push_back({"scatter_mean", {{9, 4}}, [](const Ts& x) {
                 const std::vector<int32_t> g{0, 2, 2, -1, 0, 1, 2, 0, 1};
                 return Ts{scatter_rows(x[0], g, 4, ScatterMode::Mean)};
               }});
  c.push_back({"cosine_similarity_map", {{3, 5}, {5, 4, 6}},
               [](const Ts& x) { return Ts{cosine_similarity_map(x[0], x[1])}; }});
  c.push_back({"soft_argmax", {{3, 4, 5}}, [](const Ts& x) { return Ts{soft_argmax(x[0], 0.5f)}; }, 2.0, 5e-5});
  c.push_back({"window_soft_argmax", {{3, 6, 7}}, [](const Ts& x) { return Ts{window_soft_argmax(x[0], 1, 0.7f)}; }, 2.0, 5e-5});
  c.push_back({"window_soft_argmax_r2", {{2, 5, 3}}, [](const Ts& x) { return Ts{window_soft_argmax(x[0], 2, 0.3f)}; }, 2.0, 5e-5});
  c.push_back({"slice_rows_reshape", {{6, 4}}, [](const Ts& x) {
                 return Ts{reshape(slice_rows(x[0], 1, 4), {4, 3})};
               }});
  // Views starting at offsets that are not multiples of the device's binding alignment.
  c.push_back({"slice_rows_odd_offset", {{5, 3}}, [](const Ts& x) { return Ts{relu(slice_rows(x[0], 1, 4))}; }});
  c.push_back({"concat_odd_offset", {{1, 1, 1, 3}, {1, 2, 1, 3}},
               [](const Ts& x) { return Ts{sigmoid(concat_channels({x[0], x[1]}))}; }});
  c.push_back({"transpose_odd_offset", {{5, 3}}, [](const Ts& x) { return Ts{transpose(slice_rows(x[0], 1, 4), 0, 1)}; }});
  c.push_back({"composite_reuse", {{4, 5}}, [](const Ts& x) {
                 // A tensor used twice: its gradient must accumulate.
                 return Ts{mul(x[0], sigmoid(x[0]))};
               }});
  return c;
}

}  // namespace trafficloc::tensor::testing
