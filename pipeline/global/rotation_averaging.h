// Rotation averaging: every camera's orientation at once from the relative
// rotations of verified image pairs, robust to wrong pairs.
//
// Method (Chatterjee & Govindu, "Robust relative rotation averaging",
// PAMI 2018, as GLOMAP and Theia use it):
//  1. initialisation by chaining relative rotations along the maximum
//     spanning tree of the view graph (weights: inlier counts), so that
//     the start rests on the strongest pairs and no wrong pair outside the
//     tree can pull it;
//  2. L1 refinement on the Lie algebra: each iteration linearises every
//     edge's residual rotation around the current estimate, so the unknowns
//     are one small world-frame rotation per camera with w_j - w_i = b_ij,
//     and minimises sum |b_ij - (w_j - w_i)| by iteratively reweighted
//     least squares (weights 1 / |r|); an L1 cost is a median in spirit:
//     wrong pairs pull with bounded force, the tree's mistakes are undone;
//  3. iteratively reweighted least squares with the Geman-McClure kernel
//     (weights s^2 / (s^2 + r^2)^2), which gives wrong pairs no pull at all
//     and returns the least-squares optimum of the consistent ones;
//  4. a consensus repair for cameras left in a local minimum (see
//     max_repair_rounds), then 2 and 3 again.
// Each linear step is one sparse Cholesky of the weighted graph Laplacian
// (Eigen's SimplicialLDLT: its pattern is the view graph, analysed once),
// with the anchor camera held; the three axes share the matrix.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "pipeline/model/types.h"

namespace vantage {

// The rotation from the first camera to the second of a verified pair:
// x_cam2 = rotation * x_cam1 + t, i.e. R2 R1^T for world-to-camera R.
struct RelativeRotation {
  ImageId image1 = 0;
  ImageId image2 = 0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double weight = 1;  // preference in the spanning tree (inlier count)
  // The pair's translation direction t (unit; zero when unknown), which
  // rotation averaging ignores and global positioning may use.
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

struct RotationAveragingOptions {
  int max_l1_iterations = 20;
  int max_irls_iterations = 20;
  // Geman-McClure scale. An angle, the same at any resolution: a pair
  // whose rotation disagrees with the consensus by more than a few times
  // this has lost its influence. 5 degrees is far above the uncertainty of
  // a verified pair's rotation (verification accepts at most 4 px at the
  // image: 0.23 deg at a 1,000 px focal length) and far below the error of
  // a wrong pair (usually tens of degrees).
  double irls_scale_deg = 5.0;
  // Rounds of the consensus repair (a camera left far off by a wrong
  // pair of the tree moved to the rotation most of its pairs agree on),
  // each followed by L1 and IRLS again.
  int max_repair_rounds = 3;
  // Stop iterating once no camera's update exceeds this angle.
  double tolerance_deg = 1e-5;
  std::string Check() const;
};

struct RotationAveragingResult {
  // World-to-camera rotations of the images the edges connect to the
  // anchor; the anchor keeps its spanning-tree start (the identity).
  std::map<ImageId, Eigen::Matrix3d> rotations;
  ImageId anchor = 0;
  // Per input edge, the angle between its rotation and the one the
  // estimate implies (degrees); negative for an edge outside `rotations`.
  std::vector<double> residual_deg;
  int l1_iterations = 0;
  int irls_iterations = 0;
  size_t repaired = 0;  // cameras moved by the consensus repair
};

// `edges` may connect images in several components: only the component of
// the anchor (the image with the largest summed edge weight) is estimated.
RotationAveragingResult AverageRotations(
    const std::vector<RelativeRotation>& edges,
    const RotationAveragingOptions& options = {});

// The angle of a rotation matrix, in degrees.
double RotationAngleDeg(const Eigen::Matrix3d& rotation);

}  // namespace vantage
