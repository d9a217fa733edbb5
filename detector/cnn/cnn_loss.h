// ellipse-cnn's losses (paper eq. 3-9) and CenterNet's localisation losses,
// as torch expressions. Offsets are [dx, dy, da, db, dtheta, ds] (eq. 1) in
// the last dimension.
#pragma once

#include <torch/torch.h>

namespace occ::cnn {

// CenterNet's penalty-reduced focal loss (alpha 2, beta 4) of heatmap
// logits against a Gaussian-splatted target (1 at object centres), summed
// and divided by the number of centres (at least 1). `channels` ([N, C], 1
// or 0), when defined, keeps the negatives of channel c of image n only
// where it is 1: a category that an image's dataset does not annotate is
// neither object nor background there.
torch::Tensor FocalLoss(const torch::Tensor& logits, const torch::Tensor& target,
                        const torch::Tensor& channels = {});

// Eq. 3 in offset units: the rectified dtheta_g - dtheta_p in (-1/2, 1/2].
torch::Tensor RectifiedThetaDiff(const torch::Tensor& g, const torch::Tensor& p);

// z_g - z_p per offset, dtheta rectified (eq. 3). [..., 6].
torch::Tensor OffsetDiff(const torch::Tensor& gt, const torch::Tensor& pred);

// Eq. 7 per offset: smooth-L1 KL loss with alpha = log sigma^2. [..., 6].
torch::Tensor OffsetKLLoss(const torch::Tensor& diff, const torch::Tensor& alpha);

// Eq. 4 then eq. 8: D_KL(N_g || N_p) of the ellipses normalised by Q, from
// GT and predicted offsets ([..., 6] -> [...]). s' = 2 exp(ds) - 1 is
// clamped to at least s_min so that the loss stays finite.
torch::Tensor NormalisedDivergence(const torch::Tensor& gt, const torch::Tensor& pred,
                                   double s_min = 0.05);

// Boxes as the network regresses them at a cell: [log(w / stride),
// log(h / stride), centre x - cell, centre y - cell] (cells), log sizes
// clamped to [-5, 8] as the detector decodes them.
//
// The eq. 1 offsets of an ellipse on another box of the same cell: `delta`
// are its offsets on `gt_box`'s Q, `el` = 2 sqrt(a^2 + b^2) its size (px);
// the result its offsets on `box`'s Q. Only dx, dy and ds depend on Q
// (dx = (cx - Qx) / El, ds = log((Ql / El + 1) / 2)). [..., 6].
torch::Tensor OffsetsOnPredictedBox(const torch::Tensor& delta, const torch::Tensor& gt_box,
                                    const torch::Tensor& box, const torch::Tensor& el, int stride);

// IoU of two such boxes of the same cell. [...].
torch::Tensor CentreBoxIoU(const torch::Tensor& a, const torch::Tensor& b, int stride);

// Eq. 9: exp(-alpha_d) smoothL1(d) + alpha_d / 2.
torch::Tensor ObservationLoss(const torch::Tensor& divergence, const torch::Tensor& alpha_d);

}  // namespace occ::cnn
