// The sparse pose covariance (selected inversion, and the exact move to the
// minimum-norm gauge) against the dense one it replaces: the same numbers
// with the gauge free (S^+ by eigen-decomposition) and held (S^-1 by LLT),
// on synthetic streets of two sizes; and the gauge basis is S's null space.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <iostream>
#include <map>

#include "ba/bundle_adjustment.h"
#include "ba/ceres/ceres_pose_covariance.h"
#include "ba/ceres/ceres_problem.h"
#include "ba/problem/ba_layout.h"
#include "ba/problem/gauge_null_space.h"
#include "datasets/synthetic_scene.h"

namespace vantage::internal {
namespace {

struct Case {
  int num_cameras;
  IntrinsicsRefinement intrinsics;
  GaugeFixing gauge;
};

SyntheticScene Street(int num_cameras) {
  SyntheticSceneOptions o;
  o.num_cameras = num_cameras;
  o.num_points = 60 * num_cameras;
  o.model = CameraModelId::kPinhole;
  o.noise_px = 0.5;
  o.seed = 7;
  SyntheticScene scene = SynthesizeScene(o);
  // One camera shared by all images, as a street shot with one device: an
  // intrinsics block coupled to every pose. (A focal per image of a
  // narrow-view street is nearly confounded with depth: S is then
  // conditioned near 1e12, and no two inverses agree to 1e-8.)
  auto& images = scene.initial.mutable_images();
  const CameraId shared = images.begin()->second.camera_id;
  for (auto& [id, image] : images) image.camera_id = shared;
  return scene;
}

BundleAdjustmentOptions Options(IntrinsicsRefinement intrinsics) {
  BundleAdjustmentOptions o;
  o.refine_intrinsics = intrinsics;
  o.loss = LossType::kSquared;
  o.backend = BaBackend::kCeres;
  return o;
}

BundleAdjustmentConfig Config(GaugeFixing gauge) {
  BundleAdjustmentConfig c;
  c.gauge = gauge;
  return c;
}

// Largest difference of the pose covariances relative to the largest entry.
double RelativeDifference(const PoseCovarianceResult& a,
                          const PoseCovarianceResult& b) {
  double diff = 0, scale = 0;
  for (const auto& [id, u] : a.per_image) {
    const auto& v = b.per_image.at(id);
    diff = std::max(
        diff, (u.pose_covariance - v.pose_covariance).cwiseAbs().maxCoeff());
    scale = std::max(scale, u.pose_covariance.cwiseAbs().maxCoeff());
  }
  return diff / scale;
}

// The exact pose blocks of sigma^2 S^+ (the gauge's seven null directions
// dropped, whatever the size of the others) or sigma^2 S^-1, in long
// double: the reference both double computations are held to.
std::map<ImageId, Eigen::MatrixXd> Reference(const BaLayout& layout,
                                             const CeresSchur& schur,
                                             double sigma2) {
  using MatrixXld = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const MatrixXld s = schur.s.ToDense().cast<long double>();
  MatrixXld inv;
  if (schur.columns.any_pose_held) {
    inv = s.llt().solve(MatrixXld::Identity(s.rows(), s.cols()));
  } else {
    Eigen::SelfAdjointEigenSolver<MatrixXld> eig(s);
    Eigen::Matrix<long double, Eigen::Dynamic, 1> d = eig.eigenvalues();
    for (int i = 0; i < d.size(); ++i) d[i] = i < 7 ? 0 : 1 / d[i];
    inv = eig.eigenvectors() * d.asDiagonal() * eig.eigenvectors().transpose();
  }
  std::map<ImageId, Eigen::MatrixXd> out;
  for (size_t i = 0; i < layout.pose_blocks().size(); ++i) {
    const int offset = schur.columns.pose_offset[i];
    Eigen::MatrixXd block = Eigen::MatrixXd::Zero(6, 6);
    const auto& ambient = schur.columns.pose_ambient[i];
    for (size_t a = 0; a < ambient.size() && offset >= 0; ++a) {
      for (size_t b = 0; b < ambient.size(); ++b) {
        if (ambient[a] < 6 && ambient[b] < 6) {
          block(ambient[a], ambient[b]) =
              static_cast<double>(inv(offset + a, offset + b)) * sigma2;
        }
      }
    }
    out[layout.pose_blocks()[i].image_id] = block;
  }
  return out;
}

double RelativeDifference(const PoseCovarianceResult& a,
                          const std::map<ImageId, Eigen::MatrixXd>& b) {
  double diff = 0, scale = 0;
  for (const auto& [id, u] : a.per_image) {
    diff = std::max(diff, (u.pose_covariance - b.at(id)).cwiseAbs().maxCoeff());
    scale = std::max(scale, b.at(id).cwiseAbs().maxCoeff());
  }
  return diff / scale;
}

class SparseMatchesDense : public testing::TestWithParam<Case> {};

TEST_P(SparseMatchesDense, PoseCovariance) {
  const Case& c = GetParam();
  SyntheticScene scene = Street(c.num_cameras);
  // Adjust first, so the comparison is at a solution, as in the pipeline.
  ASSERT_TRUE(
      AdjustBundle(Config(c.gauge), Options(c.intrinsics), &scene.initial)
          .usable);
  BaLayout layout(Config(c.gauge), Options(c.intrinsics), &scene.initial);
  CeresProblem ba(Options(c.intrinsics), &layout);
  const PoseCovarianceResult dense =
      EstimatePoseCovariance(ba, CovarianceSolver::kDense);
  const PoseCovarianceResult sparse =
      EstimatePoseCovariance(ba, CovarianceSolver::kSparse);
  ASSERT_EQ(dense.per_image.size(), sparse.per_image.size());
  EXPECT_EQ(dense.solver, CovarianceSolver::kDense);
  EXPECT_EQ(sparse.solver, CovarianceSolver::kSparse);  // no fallback
  EXPECT_EQ(dense.sigma2, sparse.sigma2);
  const std::map<ImageId, Eigen::MatrixXd> exact =
      Reference(layout, CeresSchurOfPoints(ba), dense.sigma2);
  const double sparse_error = RelativeDifference(sparse, exact);
  const double dense_error = RelativeDifference(dense, exact);
  std::cout << "relative error of the pose covariances: sparse " << sparse_error
            << ", dense " << dense_error << ", sparse - dense "
            << RelativeDifference(dense, sparse) << "\n";
  // A focal length refined makes S conditioned near 1e10-1e12 on these
  // streets (the focal direction's eigenvalue is ~1e-10 of the largest):
  // there no double computation holds 1e-8, the sparse one stays within
  // ~4e-7 of the exact.
  EXPECT_LT(sparse_error,
            c.intrinsics == IntrinsicsRefinement::kNone ? 1e-8 : 1e-6);
  // Where S is well conditioned, the dense path (today's) agrees too; with
  // a focal length refined the dense pseudo-inverse's cutoff (1e-10 of the
  // largest eigenvalue, in unscaled units) also drops the focal direction,
  // and the dense LLT loses digits to the conditioning.
  if (c.intrinsics == IntrinsicsRefinement::kNone) {
    EXPECT_LT(RelativeDifference(dense, sparse), 1e-8);
  }
  for (const auto& [id, u] : dense.per_image) {
    const PoseUncertainty& v = sparse.per_image.at(id);
    if (c.intrinsics != IntrinsicsRefinement::kNone) break;
    EXPECT_NEAR(v.position_std, u.position_std, 1e-7 * u.position_std);
    EXPECT_NEAR(v.rotation_std_deg, u.rotation_std_deg,
                1e-7 * u.rotation_std_deg);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Streets, SparseMatchesDense,
    testing::Values(Case{12, IntrinsicsRefinement::kNone, GaugeFixing::kNone},
                    Case{40, IntrinsicsRefinement::kNone, GaugeFixing::kNone},
                    Case{12, IntrinsicsRefinement::kFocal, GaugeFixing::kNone},
                    Case{40, IntrinsicsRefinement::kFocal, GaugeFixing::kNone},
                    Case{12, IntrinsicsRefinement::kNone,
                         GaugeFixing::kFirstImageAndScale},
                    Case{40, IntrinsicsRefinement::kFocal,
                         GaugeFixing::kFirstImageAndScale}));

void CheckNullSpace(IntrinsicsRefinement intrinsics) {
  SyntheticScene scene = Street(20);
  const BundleAdjustmentOptions options = Options(intrinsics);
  BaLayout layout(Config(GaugeFixing::kNone), options, &scene.initial);
  CeresProblem ba(options, &layout);
  const CeresSchur schur = CeresSchurOfPoints(ba);
  const Eigen::MatrixXd s = schur.s.ToDense();
  const Eigen::MatrixXd n = GaugeNullSpace(layout, schur.columns);
  ASSERT_EQ(n.rows(), s.rows());
  ASSERT_EQ(n.cols(), 7);
  EXPECT_LT((n.transpose() * n - Eigen::MatrixXd::Identity(7, 7)).norm(),
            1e-12);
  EXPECT_LT((s * n).norm(), 1e-12 * s.norm());
  // And nothing else is: S has exactly seven (near-)zero eigenvalues. (With
  // a focal length refined the eighth is ~1e-10 of the largest, below what
  // a double eigen-decomposition resolves: only checked without.)
  const Eigen::VectorXd values =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s, Eigen::EigenvaluesOnly)
          .eigenvalues();
  EXPECT_LT(std::abs(values[6]), 1e-12 * values.maxCoeff());
  if (intrinsics == IntrinsicsRefinement::kNone) {
    EXPECT_GT(values[7], 1e-8 * values.maxCoeff());
  }
}

TEST(GaugeNullSpace, IsTheNullSpaceOfS) {
  CheckNullSpace(IntrinsicsRefinement::kNone);
}

TEST(GaugeNullSpace, IsTheNullSpaceOfSWithAFocalRefined) {
  CheckNullSpace(IntrinsicsRefinement::kFocal);
}

// kAuto with the gauge held: an S whose blocks are mostly nonzero (every
// camera sees most points, as round an object) goes to the dense inverse,
// a street's banded S to the sparse one, and both give the exact pose
// covariances.
TEST(CovarianceSolverChoice, DenseForAFullSSparseForABandedOne) {
  struct Scene {
    int cameras;
    double track_length;
    int max_track;
    bool expect_dense;
  };
  for (const Scene& c : {Scene{24, 20, 24, true}, Scene{120, 3, 4, false}}) {
    SyntheticSceneOptions o;
    o.num_cameras = c.cameras;
    o.num_points = 60 * c.cameras;
    o.model = CameraModelId::kPinhole;
    o.noise_px = 0.5;
    o.mean_track_length = c.track_length;
    o.max_observations_per_point = c.max_track;
    o.seed = 11;
    SyntheticScene scene = SynthesizeScene(o);
    const BundleAdjustmentConfig config =
        Config(GaugeFixing::kFirstImageAndScale);
    const BundleAdjustmentOptions options =
        Options(IntrinsicsRefinement::kNone);
    ASSERT_TRUE(AdjustBundle(config, options, &scene.initial).usable);
    BaLayout layout(config, options, &scene.initial);
    CeresProblem ba(options, &layout);
    const CeresSchur schur = CeresSchurOfPoints(ba);
    const double fill = schur.s.BlockFill();
    const PoseCovarianceResult chosen =
        EstimatePoseCovariance(ba, CovarianceSolver::kAuto);
    std::cout << c.cameras << " cameras: " << 100 * fill
              << "% of S's blocks nonzero, "
              << (chosen.solver == CovarianceSolver::kDense ? "dense"
                                                            : "sparse")
              << "\n";
    ASSERT_GT(schur.columns.size, 60);  // above the size-only dense range
    EXPECT_EQ(fill >= 0.3, c.expect_dense);
    EXPECT_EQ(chosen.solver, c.expect_dense ? CovarianceSolver::kDense
                                            : CovarianceSolver::kSparse);
    const std::map<ImageId, Eigen::MatrixXd> exact =
        Reference(layout, schur, chosen.sigma2);
    // The long street's S is the worse conditioned (its scale drifts
    // along 120 cameras of four-view tracks): 3e-8 there, as measured.
    EXPECT_LT(RelativeDifference(chosen, exact), c.expect_dense ? 1e-8 : 1e-7)
        << c.cameras << " cameras";
  }
}

}  // namespace
}  // namespace vantage::internal
