// Ellipse offsets on the visible square Q (paper eq. 1), angle rectification
// (eq. 3), normalised ellipses (eq. 4) and the Gaussian KL divergence between
// two ellipses (eq. 8).
//
// Q = [Qx, Qy, Ql] from bbox_visib [x, y, w, h]: Qx = x + w/2, Qy = y + h/2,
// Ql = sqrt(w^2 + h^2). For an ellipse E: El = 2 sqrt(a^2 + b^2), s = Ql / El,
//   dx = s (cx - Qx) / Ql,  dy = s (cy - Qy) / Ql,
//   da = log(2 s a / Ql),   db = log(2 s b / Ql),
//   dtheta = theta / pi,    ds = log((s + 1) / 2).
// Offsets are stored in that order: [dx, dy, da, db, dtheta, ds].
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>

#include "geometry/ellipse.h"

namespace occ {

struct Square {
  double x = 0, y = 0, l = 1;  // centre and side length (px)
};

using Offsets = std::array<double, 6>;
enum OffsetIndex { kDx = 0, kDy, kDa, kDb, kDtheta, kDs };

// Q from a box [x, y, w, h] (SPEC section 2).
Square SquareFromBox(const Eigen::Vector4d& bbox);

// s = Ql / El.
double VisibilityScale(const Ellipse& e, const Square& q);

// Ellipse + Q -> offsets (eq. 1); e need not be canonical but a, b > 0.
Offsets OffsetsFromEllipse(const Ellipse& e, const Square& q);

// Offsets + Q -> ellipse (eq. 1 inverted), canonical. nullopt when the
// offsets imply s <= 0 (ds <= log(1/2)) or are not finite.
std::optional<Ellipse> EllipseFromOffsets(const Offsets& d, const Square& q);

// Eq. 3: the angle difference phi = theta_g - theta_p wrapped into
// (-pi/2, pi/2] (an axis angle has period pi). Radians in, radians out.
double RectifiedAngleDifference(double theta_g, double theta_p);

// Eq. 3 in offset units: rho(dtheta_g, dtheta_p) / pi, the rectified
// difference dtheta_g - dtheta_p used in place of z_g - z_p for dtheta.
double RectifiedThetaOffsetDifference(double dtheta_g, double dtheta_p);

// Eq. 4: the ellipse normalised by Q, from offsets: centre (dx/s, dy/s),
// semi-axes exp(da)/(2 s) and exp(db)/(2 s), angle pi dtheta, with
// s = 2 exp(ds) - 1. Equal to the ellipse in Q's frame scaled by 1/Ql.
// nullopt when s <= 0. The result is not re-canonicalised (a may be < b).
std::optional<Ellipse> NormalisedEllipse(const Offsets& d);

// The same normalisation applied to an ellipse in pixels: ((c - Q)/Ql,
// a/Ql, b/Ql, theta).
Ellipse NormaliseByQ(const Ellipse& e, const Square& q);

// D_KL(N_g || N_p) between the Gaussians N(c, T diag(a^2, b^2) T^T) of two
// ellipses (eq. 8): 0.5 tr(Sp^-1 Sg) + 0.5 (mp - mg)^T Sp^-1 (mp - mg) - 1
// + 0.5 ln(det Sp / det Sg). Zero iff the ellipses are equal.
double GaussianKL(const Ellipse& g, const Ellipse& p);

// The paper's divergence between a GT and a predicted ellipse, both
// normalised by the same Q (eq. 4 then eq. 8).
double NormalisedDivergence(const Ellipse& g, const Ellipse& p, const Square& q);

}  // namespace occ
