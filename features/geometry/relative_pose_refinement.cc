#include "features/geometry/relative_pose_refinement.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <utility>

namespace vantage {
namespace {

template <typename T>
Eigen::Matrix<T, 3, 3> Skew(const T* v) {
  Eigen::Matrix<T, 3, 3> m;
  m << T(0), -v[2], v[1], v[2], T(0), -v[0], -v[1], v[0], T(0);
  return m;
}

// Signed Sampson distance x2' E x1 / |(E x1)_xy, (E' x2)_xy| of one match.
template <typename T>
T Sampson(const Eigen::Matrix<T, 3, 3>& E, const Eigen::Matrix<T, 3, 1>& x1,
          const Eigen::Matrix<T, 3, 1>& x2) {
  const Eigen::Matrix<T, 3, 1> ex1 = E * x1;
  const Eigen::Matrix<T, 3, 1> etx2 = E.transpose() * x2;
  const T denominator =
      ex1(0) * ex1(0) + ex1(1) * ex1(1) + etx2(0) * etx2(0) + etx2(1) * etx2(1);
  // A zero denominator means E x1 = 0: the point is the epipole; no error.
  if (!(denominator > T(0))) return T(0);
  return x2.dot(ex1) / sqrt(denominator);
}

struct SampsonCost {
  SampsonCost(const Eigen::Vector2d& x1, const Eigen::Vector2d& x2)
      : x1(x1), x2(x2) {}

  template <typename T>
  bool operator()(const T* angle_axis, const T* t, T* residual) const {
    Eigen::Matrix<T, 3, 3> R;
    ceres::AngleAxisToRotationMatrix(angle_axis,
                                     ceres::ColumnMajorAdapter3x3(R.data()));
    const Eigen::Matrix<T, 3, 1> p1(T(x1.x()), T(x1.y()), T(1));
    const Eigen::Matrix<T, 3, 1> p2(T(x2.x()), T(x2.y()), T(1));
    residual[0] = Sampson<T>(Skew(t) * R, p1, p2);
    return true;
  }

  Eigen::Vector2d x1, x2;
};

// See RefineRelativePose. Five unknowns: three for R, two for t on the
// sphere. The covariance is (J^T J)^-1 of the robustified tangent-space
// Jacobian (what Ceres' Covariance would compute), from one eigen
// decomposition of the 5x5 matrix; a rank-deficient problem (a pair
// without parallax fixes no baseline direction) has no answer: infinity.
double RotationStdDeg(ceres::Problem* problem, double final_cost,
                      size_t num_residuals) {
  constexpr int kUnknowns = 5;
  using Matrix5d = Eigen::Matrix<double, kUnknowns, kUnknowns>;
  const double kInfinity = std::numeric_limits<double>::infinity();
  if (num_residuals <= kUnknowns) return kInfinity;
  ceres::CRSMatrix jacobian;
  if (!problem->Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr,
                         nullptr, &jacobian) ||
      jacobian.num_cols != kUnknowns) {
    return kInfinity;
  }
  Matrix5d jtj = Matrix5d::Zero();
  for (int row = 0; row < jacobian.num_rows; ++row) {
    for (int a = jacobian.rows[row]; a < jacobian.rows[row + 1]; ++a) {
      for (int b = jacobian.rows[row]; b < jacobian.rows[row + 1]; ++b) {
        jtj(jacobian.cols[a], jacobian.cols[b]) +=
            jacobian.values[a] * jacobian.values[b];
      }
    }
  }
  const Eigen::SelfAdjointEigenSolver<Matrix5d> eigen(jtj);
  const Eigen::Matrix<double, kUnknowns, 1>& values = eigen.eigenvalues();
  // Ceres' threshold for rank deficiency (min_reciprocal_condition_number).
  if (!(values(0) > 1e-14 * values(kUnknowns - 1))) return kInfinity;
  const Matrix5d covariance = eigen.eigenvectors() *
                              values.cwiseInverse().asDiagonal() *
                              eigen.eigenvectors().transpose();
  // The angle-axis block comes first (the residuals' first parameter).
  const Eigen::Matrix3d rotation_block = covariance.topLeftCorner<3, 3>();
  // Ceres' cost is half the sum of (robustified) squares.
  const double sigma_sq = 2.0 * final_cost / (num_residuals - kUnknowns);
  const double largest =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(rotation_block)
          .eigenvalues()
          .maxCoeff();
  if (!(largest >= 0) || !std::isfinite(largest)) return kInfinity;
  return std::sqrt(sigma_sq * largest) * 180.0 / M_PI;
}

}  // namespace

Eigen::Matrix3d EssentialFromPose(const Eigen::Matrix3d& R,
                                  const Eigen::Vector3d& t) {
  return Skew(t.data()) * R;
}

double SampsonDistance(const Eigen::Matrix3d& E, const Eigen::Vector2d& x1,
                       const Eigen::Vector2d& x2) {
  return std::abs(Sampson<double>(E, x1.homogeneous(), x2.homogeneous()));
}

void RefineRelativePose(const std::vector<Eigen::Vector2d>& points1,
                        const std::vector<Eigen::Vector2d>& points2,
                        double loss_scale, Eigen::Matrix3d* R,
                        Eigen::Vector3d* t, double* rotation_std_deg) {
  if (rotation_std_deg != nullptr) {
    *rotation_std_deg = std::numeric_limits<double>::infinity();
  }
  double angle_axis[3];
  const double* rotation = R->data();  // column-major, as Eigen stores it
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(rotation),
                                   angle_axis);
  Eigen::Vector3d translation = t->normalized();
  ceres::CauchyLoss loss(loss_scale);  // shared by every residual
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (size_t i = 0; i < points1.size(); ++i) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<SampsonCost, 1, 3, 3>(
            new SampsonCost(points1[i], points2[i])),
        &loss, angle_axis, translation.data());
  }
  // t is a direction: two degrees of freedom on the unit sphere.
  problem.SetManifold(translation.data(), new ceres::SphereManifold<3>());
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 50;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return;  // keep the starting pose
  ceres::AngleAxisToRotationMatrix(angle_axis,
                                   ceres::ColumnMajorAdapter3x3(R->data()));
  *t = translation.normalized();
  if (rotation_std_deg != nullptr) {
    *rotation_std_deg =
        RotationStdDeg(&problem, summary.final_cost, points1.size());
  }
}

}  // namespace vantage
