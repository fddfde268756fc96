#pragma once
// The training losses of the paper (Sec. 4.6), computed on the host in double precision with
// their analytic gradients (the network uploads only the gradients). Each returns the loss and
// d loss / d input for every input, same layout as the input.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trafficloc/geometry/gal_masks.hpp"

namespace trafficloc::train {

struct LossGrad {
  double loss = 0;
  std::vector<double> grad;  // one per input value
};

// Balanced binary cross-entropy on logits: the mean over positives and the mean over negatives
// weigh equally (positives are rare: few groups are seen, few patches lie on a group's ray).
// label: 1 positive, 0 negative, -1 ignored. An empty class contributes nothing.
LossGrad balanced_bce_with_logits(const std::vector<double>& logits, const std::vector<std::int8_t>& labels);

enum class GalVariant { bce, l1 };  // paper: BCE on sigmoid(logit); the authors' code: L1 on it
// Geometry-guided Attention Loss on one direction's raw logits (heads, rows, cols), supervised
// through their mean over heads by labels (rows, cols) (gal_masks.hpp).
LossGrad gal_loss(const std::vector<double>& logits, int heads, const std::vector<std::int8_t>& labels,
                  GalVariant variant = GalVariant::bce);

struct ContrastiveOptions {
  double positive_margin = 0.2;  // m_p, on cosine distances 1 - f_a.f_b of unit vectors (cos >= 0.8)
  double negative_margin = 1.8;  // m_n (cos <= -0.8)
  double gamma = 10.0;
  double safe_radius = 1.0;      // patches: pairs closer than this are not negatives
  bool intra = true;             // ICL (inter + intra-modal pairs); false: NCL (inter only)
};
// Inter-intra Contrastive Learning over K sampled pairs: points (K x C) and patches (K x C),
// unit rows, pair i matched; positions (K) are the pairs' ground-truth patch positions. Circle
// loss in distance form per anchor, log(1 + sum_p exp(a_p (d_p - m_p)) sum_n exp(a_n (m_n - d_n))) / gamma
// with d = 1 - cos, a_p = gamma max(0, d_p - m_p), a_n = gamma max(0, m_n - d_n) held constant,
// averaged over anchors (the authors' `log_contrastive`, divided by its scale). grad: first K * C values for the
// points, then K * C for the patches.
LossGrad contrastive_loss(const std::vector<double>& points, const std::vector<double>& patches, int channels,
                          const std::vector<Eigen::Vector2d>& positions, const ContrastiveOptions& options = {});
// The same loss with the pair weights a_p, a_n given (2K x 2K, from circle_weights at some
// features): its gradient is the exact derivative, which the finite-difference test checks.
Eigen::MatrixXd circle_weights(const std::vector<double>& points, const std::vector<double>& patches, int channels,
                               const ContrastiveOptions& options = {});
LossGrad contrastive_loss_with_weights(const std::vector<double>& points, const std::vector<double>& patches, int channels,
                                       const std::vector<Eigen::Vector2d>& positions, const ContrastiveOptions& options,
                                       const Eigen::MatrixXd& weights);

// Mean Euclidean distance between predicted and target 2-D positions (K x 2): DTA and the
// fine L2 term.
LossGrad mean_l2_distance(const std::vector<double>& predicted, const std::vector<Eigen::Vector2d>& target);

// Cross-entropy of logits (K x cells) against one target cell per row, averaged over rows.
LossGrad cross_entropy(const std::vector<double>& logits, int cells, const std::vector<int>& target);

}  // namespace trafficloc::train
