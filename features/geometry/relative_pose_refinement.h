// Non-linear refinement of a relative pose (R, t) on its inlier
// correspondences, minimising the Sampson error of E = [t]x R with Ceres.
// OpenCV's USAC returns an essential matrix fitted through a minimal or
// local-optimisation sample; refining on all inliers brings the rotation
// error on noisy data down to what the data supports (about 4x lower on the
// synthetic scenes of verification_test.cc).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace vantage {

// `points1`/`points2` are normalised image coordinates of the inliers.
// `R` and `t` (x2 = R x1 + t) are the starting point and are overwritten;
// |t| stays 1. `loss_scale` is the Cauchy loss scale in normalised units.
// If `rotation_std_deg` is given, it receives the standard deviation of the
// refined rotation: the square root of the largest eigenvalue of the
// rotation block of sigma^2 (J'J)^-1 (robustified J, sigma^2 from the final
// residuals over n - 5 degrees of freedom), in degrees; infinity when the
// pose is not determined (rank-deficient J'J or too few matches).
// Deterministic (one thread).
void RefineRelativePose(const std::vector<Eigen::Vector2d>& points1,
                        const std::vector<Eigen::Vector2d>& points2,
                        double loss_scale, Eigen::Matrix3d* R,
                        Eigen::Vector3d* t, double* rotation_std_deg = nullptr);

// Sampson distance of a correspondence to the epipolar geometry E, in the
// units of the (normalised) points.
double SampsonDistance(const Eigen::Matrix3d& E, const Eigen::Vector2d& x1,
                       const Eigen::Vector2d& x2);

// [t]x R, the essential matrix of a relative pose.
Eigen::Matrix3d EssentialFromPose(const Eigen::Matrix3d& R,
                                  const Eigen::Vector3d& t);

}  // namespace vantage
