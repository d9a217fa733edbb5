// Ceres refinements from an initial ellipsoid (private to estimator/).
//
// Parameters: angle-axis rotation (3), centre (3, mm), log semi-axes (3).
// e-var and evar-kl evaluate their Jacobians analytically (refine.cc's
// AnalyticOffsetCost, checked against Jets in tests) and hand Ceres the
// problem compressed to 10 residuals with the same normal equations and
// cost (CompressedOffsetCost); bbox-plus uses Jets.
// A step that puts the ellipsoid across a camera's principal plane is
// rejected (its residuals are not evaluated: the projection would be a
// phantom). One problem per object, solved single-threaded (the caller
// parallelises over objects), Levenberg-Marquardt with dense QR.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "estimator/estimator.h"

namespace occ::internal {

// e-var (with_kl false) and evar-kl (with_kl true): eq. 12 without or with
// its divergence term.
std::optional<Ellipsoid> RefineOffsets(const Track& track, const Ellipsoid& init, bool with_kl,
                                       const EstimatorOptions& options, std::string* reason);

// The residuals RefineOffsets minimises, at e: per view the six offset
// residuals (e_ij - tau_ij) / sigma_ij (theta rectified, eq. 3), then with_kl
// the divergence residual kappa_ij / sigma_obs_ij (eq. 12 in full: half the
// sum of their squares is the cost). nullopt when e does not project to an
// ellipse in some view (lying across its principal plane).
std::optional<std::vector<double>> OffsetResiduals(const Track& track, const Ellipsoid& e,
                                                   bool with_kl, const EstimatorOptions& options,
                                                   std::string* reason);

// The refinement's parameters of an ellipsoid: angle-axis rotation (3),
// centre (3), log semi-axes (3).
using RefineParams = std::array<double, 9>;
RefineParams ToRefineParams(const Ellipsoid& e);

// How the Jacobian is computed: analytic, or by forward-mode automatic
// differentiation (Ceres Jets, the reference); kCompressed is what
// RefineOffsets hands Ceres: the analytic residuals and Jacobian compressed
// to 10 rows with the same J^T J, J^T r and |r| (refine.cc,
// CompressedOffsetCost), not the residuals themselves.
enum class Derivatives { kAnalytic, kAutomatic, kCompressed };

// OffsetResiduals at parameters x, and when jacobian is not null its
// row-major Jacobian (residuals x 9). False (with the reason) where
// OffsetResiduals is nullopt.
bool EvaluateOffsetResiduals(const Track& track, const RefineParams& x, bool with_kl,
                             const EstimatorOptions& options, Derivatives derivatives,
                             std::vector<double>* residuals, std::vector<double>* jacobian,
                             std::string* reason);

// bbox-plus: the four edges of the projected ellipse's box, clipped to the
// image when its size is known, against the detected box (pixels).
std::optional<Ellipsoid> RefineBoxes(const Track& track, const Ellipsoid& init,
                                     const EstimatorOptions& options, std::string* reason);

}  // namespace occ::internal
