#include "pipeline/global/global_positioning.h"

#include <ceres/ceres.h>

#include "pipeline/global/positioning_solver.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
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

// Points where their rays pass closest, scales 1 / depth (see the header).
void StartPointsFromCenters(
    const std::vector<PositioningObservation>& observations,
    const std::vector<Eigen::Vector3d>& centers,
    std::vector<Eigen::Vector3d>* points, std::vector<double>* scales) {
  // Rays within a degree of parallel fix the depth to no better than the
  // baseline over the angle (57 baselines at one degree): no intersection.
  const double min_parallax_sin2 = std::pow(std::sin(M_PI / 180), 2);
  const size_t n = points->size();
  std::vector<Eigen::Matrix3d> a(n, Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> b(n, Eigen::Vector3d::Zero());
  for (const PositioningObservation& o : observations) {
    const Eigen::Matrix3d p =
        Eigen::Matrix3d::Identity() - o.direction * o.direction.transpose();
    a[o.point] += p;
    b[o.point] += p * centers[o.camera];
  }
  std::vector<bool> placed(n, false);
  for (size_t i = 0; i < n; ++i) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
    eigen.computeDirect(a[i], Eigen::EigenvaluesOnly);
    const Eigen::Vector3d values = eigen.eigenvalues();
    if (values(2) > 0 && values(0) >= min_parallax_sin2 * values(2)) {
      (*points)[i] = a[i].ldlt().solve(b[i]);
      placed[i] = true;
    }
  }
  std::vector<double> depths;
  for (const PositioningObservation& o : observations) {
    if (placed[o.point]) {
      depths.push_back(o.direction.dot((*points)[o.point] - centers[o.camera]));
    }
  }
  double typical = 1;
  if (!depths.empty()) {
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2,
                     depths.end());
    typical = std::max(depths[depths.size() / 2], 1e-6);
  }
  std::vector<bool> started = placed;
  for (const PositioningObservation& o : observations) {
    if (started[o.point]) continue;
    (*points)[o.point] = centers[o.camera] + typical * o.direction;
    started[o.point] = true;
  }
  for (size_t k = 0; k < observations.size(); ++k) {
    const PositioningObservation& o = observations[k];
    const Eigen::Vector3d v = (*points)[o.point] - centers[o.camera];
    const double norm2 = v.squaredNorm();
    (*scales)[k] = norm2 > 0 ? std::max(1e-5, o.direction.dot(v) / norm2) : 1.0;
  }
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
    const std::vector<CameraDirection>& camera_directions,
    const std::vector<Eigen::Vector3d>& initial_centers) {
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
  if (initial_centers.size() == num_cameras) {
    result.centers = initial_centers;
    StartPointsFromCenters(observations, result.centers, &result.points,
                           &scales);
  }
  if (options.use_ceres) {
    SolveWithCeres(observations, options, &result, &scales);
  } else {
    SolvePositioning(observations, camera_directions, options, &result.centers,
                     &result.points, &scales, &result);
  }
  return result;
}

}  // namespace vantage
