#include "pipeline/global/global_positioning.h"

#include <ceres/ceres.h>

#include "pipeline/global/positioning_solver.h"

#include <random>

namespace vantage {

namespace {

// r = w (d - s (X - c)) with its analytic Jacobians: dr/dc = w s I,
// dr/dX = -w s I, dr/ds = -w (X - c).
class RayResidual : public ceres::SizedCostFunction<3, 3, 3, 1> {
 public:
  RayResidual(const Eigen::Vector3d& direction, double weight)
      : direction_(direction), weight_(weight) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> c(parameters[0]);
    const Eigen::Map<const Eigen::Vector3d> x(parameters[1]);
    const double s = parameters[2][0];
    const Eigen::Vector3d v = x - c;
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = weight_ * (direction_ - s * v);
    if (jacobians == nullptr) return true;
    using Block = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
    const Eigen::Matrix3d d_center = weight_ * s * Eigen::Matrix3d::Identity();
    if (jacobians[0] != nullptr) {
      Block j(jacobians[0]);
      j = d_center;
    }
    if (jacobians[1] != nullptr) {
      Block j(jacobians[1]);
      j = -d_center;
    }
    if (jacobians[2] != nullptr) {
      Eigen::Map<Eigen::Vector3d> j(jacobians[2]);
      j = -weight_ * v;
    }
    return true;
  }

 private:
  Eigen::Vector3d direction_;
  double weight_;
};

// The same problem through Ceres (SPARSE_NORMAL_CHOLESKY): the reference
// the native solver is tested against.
void SolveWithCeres(const std::vector<PositioningObservation>& observations,
                    const GlobalPositioningOptions& options,
                    GlobalPositioningResult* result,
                    std::vector<double>* scales_in) {
  std::vector<double>& scales = *scales_in;
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::HuberLoss loss(options.loss_scale);
  for (size_t k = 0; k < observations.size(); ++k) {
    const PositioningObservation& o = observations[k];
    problem.AddResidualBlock(new RayResidual(o.direction, o.weight), &loss,
                             result->centers[o.camera].data(),
                             result->points[o.point].data(), &scales[k]);
    // A tiny positive floor: a ray cannot point away from its point.
    problem.SetParameterLowerBound(&scales[k], 0, 1e-5);
  }
  ceres::Solver::Options solver;
  // The normal equations whole, by CHOLMOD: measured faster than Ceres'
  // Schur elimination of the one-value scale blocks (11.7 against 12.9 s
  // for 100 iterations on 300 synthetic images), and with no locks, so
  // its residuals can be evaluated on several threads with the same bits.
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.num_threads = options.threads;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result->iterations = static_cast<int>(summary.iterations.size());
  result->initial_cost = summary.initial_cost;
  result->final_cost = summary.final_cost;
  result->usable = summary.IsSolutionUsable();
  result->message = summary.message;
}

}  // namespace

std::string GlobalPositioningOptions::Check() const {
  if (!(loss_scale > 0)) return "global positioning: loss scale must be > 0";
  if (max_iterations < 1) return "global positioning: iterations must be >= 1";
  if (!(function_tolerance > 0)) {
    return "global positioning: function tolerance must be > 0";
  }
  if (threads < 1) return "global positioning: threads must be >= 1";
  return "";
}

GlobalPositioningResult PositionCamerasAndPoints(
    size_t num_cameras, size_t num_points,
    const std::vector<PositioningObservation>& observations,
    const GlobalPositioningOptions& options,
    const std::vector<CameraDirection>& camera_directions) {
  GlobalPositioningResult result;
  // The start: uniform in a cube (its size is arbitrary: the scales absorb
  // it), drawn in a fixed order from the seed.
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  auto random_vector = [&] {
    const double x = uniform(rng), y = uniform(rng), z = uniform(rng);
    return Eigen::Vector3d(x, y, z);
  };
  result.centers.resize(num_cameras);
  result.points.resize(num_points);
  for (Eigen::Vector3d& c : result.centers) c = random_vector();
  for (Eigen::Vector3d& p : result.points) p = random_vector();
  std::vector<double> scales(observations.size(), 1.0);
  if (observations.empty()) return result;
  if (options.use_ceres) {
    SolveWithCeres(observations, options, &result, &scales);
  } else {
    SolvePositioning(observations, camera_directions, options, &result.centers,
                     &result.points, &scales, &result);
  }
  return result;
}

}  // namespace vantage
