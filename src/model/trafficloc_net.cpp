#include "trafficloc/model/trafficloc_net.hpp"

#include "trafficloc/core/error.hpp"
#include "trafficloc/io/image.hpp"
#include "trafficloc/model/positional_encoding.hpp"
#include "trafficloc/tensor/ops.hpp"

namespace trafficloc::model {

using namespace tensor;

TrafficLocNet::TrafficLocNet(const nn::Scope& s, const ModelConfig& c)
    : Module(s), config((validate(c), c)), image_encoder(make_image_encoder(child("image_encoder"), c)),
      point_encoder(child("point_encoder"), c), fusion(child("fusion"), c),
      frustum_hidden(child("frustum_hidden"), c.dim, c.dim / 2), frustum_out(child("frustum_out"), c.dim / 2, 1),
      point_coarse_head(child("point_coarse_head"), c.dim, c.dim),
      image_coarse_head(child("image_coarse_head"), c.dim, c.dim, false),
      point_fine_head(child("point_fine_head"), c.dim + c.point_channels, c.fine_channels) {
  if (c.token_blocks > 0) token_blocks = std::make_unique<RefineBlocks>(child("token_blocks"), c.dim, c.token_blocks);
  if (c.fine_blocks > 0)
    fine_blocks = std::make_unique<RefineBlocks>(child("fine_blocks"), c.fine_channels, c.fine_blocks);
  if (c.fine_context)
    fine_context_head =
        std::make_unique<nn::Linear>(child("fine_context_head"), c.dim, c.fine_channels, true, nn::Init::constant(0.f));
  const std::vector<float> pe = patch_positional_encoding(c.grid_cols(), c.grid_rows(), c.dim);
  buffer(patch_encoding, "patch_encoding", Tensor::from_host(backend(), {c.patches(), c.dim}, std::span<const float>(pe)));
  // The heads stay f32 under fp16 storage: their outputs are ranked, thresholded and
  // soft-argmaxed, and fp16 there moved poses by tenths of a degree (docs/edge_runtime.md).
  for (nn::Module* head : std::initializer_list<nn::Module*>{&frustum_hidden, &frustum_out, &point_coarse_head,
                                                             &image_coarse_head, &point_fine_head})
    head->keep_f32_storage();
  if (fine_context_head) fine_context_head->keep_f32_storage();  // added to the f32 fine map
  if (fine_blocks) fine_blocks->keep_f32_storage();              // the fine map stays f32
}

EncodedImage TrafficLocNet::encode_image(const Tensor& image) const {
  const ImageFeatures f = (*image_encoder)(image);
  Tensor patches = f.patches;
  if (token_blocks) {  // the (patches, dim) rows, row-major over the grid, as a (1, dim, rows, cols) map
    const Tensor map = reshape(transpose(patches, 0, 1), {1, config.dim, config.grid_rows(), config.grid_cols()});
    patches = transpose(reshape((*token_blocks)(map), {config.dim, config.patches()}), 0, 1);
  }
  EncodedImage e;
  e.tokens = reshape(add(patches, patch_encoding), {1, config.patches(), config.dim});
  const Tensor fm = fine_blocks ? (*fine_blocks)(f.fine_map) : f.fine_map;
  // Cell-major (one row per cell) so that fine matching gathers a window's cells as rows.
  e.fine_map = l2_normalize(transpose(reshape(fm, {fm.dim(1), fm.dim(2) * fm.dim(3)}), 0, 1), 1);
  return e;
}

namespace {
// Rows of (R, C) tensors side by side: (R, Ca + Cb).
Tensor concat_columns(const Tensor& a, const Tensor& b) {
  const Tensor c = concat_channels({reshape(a, {a.dim(0), a.dim(1), 1, 1}), reshape(b, {b.dim(0), b.dim(1), 1, 1})});
  return reshape(c, {a.dim(0), a.dim(1) + b.dim(1)});
}
}  // namespace

TileOutput TrafficLocNet::match_tile(const EncodedImage& image, const TileInput& tile, bool want_logits) const {
  const PointFeatures pf = point_encoder(tile);
  const int64_t m = pf.groups.dim(0);
  const std::vector<float> pe = point_positional_encoding(tile.groups.centres, config.dim);
  const Tensor points = add(pf.groups, host_tensor({m, config.dim}, pe));
  const FusedFeatures fused = fusion(image.tokens, reshape(points, {1, m, config.dim}), want_logits);
  const Tensor pts = reshape(fused.points, {m, config.dim});
  const Tensor img = reshape(fused.image, {config.patches(), config.dim});
  TileOutput out;
  out.frustum_logits = frustum_out(frustum_hidden(pts, Activation::GELU));
  out.point_coarse = l2_normalize(point_coarse_head(pts), 1);
  // (dim, patches) = W img^T: the GEMM reads the tokens transposed.
  out.image_coarse =
      l2_normalize(matmul(image_coarse_head.weight, cast(img, image_coarse_head.weight.dtype()), false, true), 0);
  out.similarity = matmul(out.point_coarse, out.image_coarse);
  std::vector<int32_t> centre_rows(tile.groups.centre_indices.begin(), tile.groups.centre_indices.end());
  out.point_fine = l2_normalize(point_fine_head(concat_columns(pts, gather_rows(pf.points, centre_rows))), 1);
  if (fine_context_head) out.image_fine_context = (*fine_context_head)(img);
  out.logits_i2p = fused.logits_i2p;
  out.logits_p2i = fused.logits_p2i;
  return out;
}

Tensor TrafficLocNet::fine_logits(const EncodedImage& image, const TileOutput& tile,
                                  const std::vector<int32_t>& rows,
                                  const std::vector<Eigen::Vector2i>& top_left) const {
  TL_CHECK(rows.size() == top_left.size() && !rows.empty(), "fine matching: one window per group");
  const int w = config.window, fw = config.fine_width(), fh = config.fine_height();
  const int64_t k = int64_t(rows.size()), cells = int64_t(w) * w, channels = image.fine_map.dim(1);
  // Only the window's cells: their feature rows gathered cell-major (row c * k + i is cell c of
  // group i's window), times the group's unit feature broadcast over the cells, summed over
  // channels. (Matching against the whole fine map first cost K x cells of the map, 150 times
  // the windows' work.)
  std::vector<int32_t> cell_rows(std::size_t(cells * k));
  for (int64_t i = 0; i < k; ++i) {
    const Eigen::Vector2i& tl = top_left[std::size_t(i)];
    TL_CHECK(tl.x() >= 0 && tl.y() >= 0 && tl.x() + w <= fw && tl.y() + w <= fh, "fine matching: window outside the map");
    for (int r = 0; r < w; ++r)
      for (int c = 0; c < w; ++c)
        cell_rows[std::size_t((r * w + c) * k + i)] = int32_t(int64_t(tl.y() + r) * fw + tl.x() + c);
  }
  Tensor cell_features = gather_rows(image.fine_map, cell_rows);
  if (fine_context_head) {
    // Each cell gets its patch's context, and is unit length again.
    TL_CHECK(tile.image_fine_context.defined(), "fine matching: the tile was matched without the fine context");
    const int per_patch = config.patch_stride / config.fine_stride, gc = config.grid_cols();
    std::vector<int32_t> patch_rows(cell_rows.size());
    for (std::size_t r = 0; r < cell_rows.size(); ++r)
      patch_rows[r] = (cell_rows[r] / fw / per_patch) * gc + (cell_rows[r] % fw) / per_patch;
    cell_features = l2_normalize(add(cell_features, gather_rows(tile.image_fine_context, patch_rows)), 1);
  }
  const Tensor window_features = reshape(cell_features, {cells, k, channels});
  const Tensor dots = sum(mul(window_features, gather_rows(tile.point_fine, rows)), 2);  // (cells, k)
  return scale(reshape(transpose(dots, 0, 1), {k, w, w}), 1.f / config.fine_temperature);
}

Tensor image_tensor(Backend& backend, const RgbImage& image, tensor::DType dtype) {
  const int h = image.height, w = image.width;
  std::vector<float> v(std::size_t(3) * h * w);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        v[(std::size_t(c) * h + y) * w + x] = image.at(x, y)[c];
  return Tensor::from_host_as(backend, {1, 3, h, w}, std::span<const float>(v), dtype);
}

}  // namespace trafficloc::model
