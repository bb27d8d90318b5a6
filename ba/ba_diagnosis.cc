#include "ba/ba_diagnosis.h"

#include "ba/problem/bundle_adjustment_options.h"
#include "ba/problem/rotation_jacobian.h"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace vantage::internal {

namespace {

// Divergence: consecutive rejected steps. Five in a row shrink the trust
// region by 2 * 4 * 8 * 16 * 32 = 2^15: the linear model is wrong at every
// step length tried, not just too long.
constexpr int kMaxRejectedStreak = 5;
// Outliers: the largest 1% of squared errors carry this share of their sum
// at most. Gaussian pixel noise (|r|^2 ~ sigma^2 chi^2 with 2 degrees of
// freedom) puts 5.6% there; 25% is over four times that.
constexpr double kMaxTopPercentShare = 0.25;
// ... and at most 1% of errors beyond 5 robust sigmas, where Gaussian noise
// puts 4e-6 (exp(-12.5)); sigma from the median error (Rayleigh: median =
// 1.1774 sigma), which outliers barely move.
constexpr double kOutlierSigmas = 5.0;
constexpr double kMaxBeyondShare = 0.01;
constexpr double kRayleighMedian = 1.1774;
// Loss scale: with Gaussian noise at the scale, 61% of errors pass it
// (exp(-1/2)); beyond half of them the robust loss bends on good
// observations (Huber's 95% efficiency needs the scale at ~1.35 sigma).
constexpr double kMaxBeyondScaleShare = 0.5;
// A camera's own block of S, Jacobi-scaled (unit diagonal, so units drop
// out): its condition number is the squared ratio of the worst- to the
// best-determined direction's standard deviation. 1e6: one direction of
// the camera known 1000 times less well than another (BAL's Ladybug and
// Dubrovnik cameras: at most 2.5e3).
constexpr double kMaxCameraCondition = 1e6;
// A point's 3x3 information: its condition is about 1 / (triangulation
// angle)^2; 3.3e5 is an angle of 0.1 degrees, where depth is 570 times less
// certain than the lateral position.
constexpr double kMaxPointCondition = 3.3e5;
// ... and more than 10% of the points so poorly triangulated is a symptom.
constexpr double kMaxPoorPointShare = 0.10;
// Pose uncertainty: a camera centre known to worse than 1% of the spread
// of the camera centres (RMS distance from their centroid): the shape of
// the reconstruction is then uncertain at that scale.
constexpr double kMaxRelativePositionStd = 0.01;
// Slow solve: a dense factorisation of S costs n^3/3 whatever S's
// sparsity; with under kDenseMinBlockFill of its blocks nonzero and more
// than 20 blocks, the sparse factorisation does a fraction of that work.
constexpr int kMinBlocksForSlowSolve = 20;

std::string Format(const char* format, double a, double b = 0, double c = 0) {
  char text[256];
  std::snprintf(text, sizeof(text), format, a, b, c);
  return text;
}

BaSymptom Divergence(const DiagnosisInput& in) {
  int streak = 0, longest = 0;
  for (const BaStep& s : in.steps) {
    streak = s.accepted ? 0 : streak + 1;
    longest = std::max(longest, streak);
  }
  BaSymptom out;
  out.name = "divergence-or-oscillation";
  out.value = longest;
  out.threshold = kMaxRejectedStreak;
  out.present = longest >= kMaxRejectedStreak || in.hit_min_radius;
  out.measured = Format("longest run of rejected steps %.0f (fires at %.0f)",
                        longest, kMaxRejectedStreak) +
                 (in.hit_min_radius ? "; lambda reached its ceiling (trust "
                                      "region radius at its minimum)"
                                    : "");
  out.cause =
      "the linearisation is poor where the solver is: initial poses or points "
      "far off (wrong rotations, points behind or near the camera planes), "
      "wrong intrinsics, or a robust loss deep in its non-convex part";
  out.fix =
      "start closer (re-initialise the worst cameras, triangulate again with "
      "the current poses, fix intrinsics first), remove observations with "
      "huge initial errors, or use Huber rather than Cauchy";
  return out;
}

void OutlierSymptoms(const std::vector<double>& squared,
                     const DiagnosisInput& in, std::vector<BaSymptom>* out) {
  std::vector<double> sorted = squared;
  std::sort(sorted.begin(), sorted.end());
  const double total = std::accumulate(sorted.begin(), sorted.end(), 0.0);
  const size_t top = std::max<size_t>(1, sorted.size() / 100);
  double top_sum = 0;
  for (size_t i = sorted.size() - std::min(top, sorted.size());
       i < sorted.size(); ++i) {
    top_sum += sorted[i];
  }
  const double top_share = total > 0 ? top_sum / total : 0.0;
  const double median =
      sorted.empty() ? 0.0 : std::sqrt(sorted[sorted.size() / 2]);
  const double sigma = median / kRayleighMedian;
  const double limit = kOutlierSigmas * sigma;
  size_t beyond = 0, beyond_scale = 0;
  for (double s : sorted) {
    beyond += s > limit * limit;
    beyond_scale += s > in.loss_scale * in.loss_scale;
  }
  const double n = std::max<double>(1, sorted.size());
  BaSymptom o;
  o.name = "outliers";
  o.value = top_share;
  o.threshold = kMaxTopPercentShare;
  o.present = top_share > kMaxTopPercentShare || beyond / n > kMaxBeyondShare;
  o.measured =
      Format(
          "largest 1%% of errors carry %.1f%% of the squared error (fires "
          "above %.0f%%; Gaussian noise: 5.6%%); ",
          100 * top_share, 100 * kMaxTopPercentShare) +
      Format("%.2f%% of errors beyond 5 sigma = %.3g px (fires above 1%%)",
             100 * beyond / n, limit);
  o.cause =
      "gross mismatches (wrong feature matches, moving objects) among "
      "the observations";
  o.fix = in.loss == LossType::kSquared
              ? "use a robust loss (--loss huber, scale ~2x the noise) and "
                "remove observations beyond ~4 sigma, then adjust again"
              : "remove observations beyond ~4 sigma after this adjustment "
                "and adjust again (the robust loss only limits their pull)";
  out->push_back(o);

  if (in.loss == LossType::kSquared) return;
  BaSymptom s;
  s.name = "loss-scale";
  s.value = beyond_scale / n;
  s.threshold = kMaxBeyondScaleShare;
  s.present = s.value > kMaxBeyondScaleShare;
  s.measured = Format(
      "%.0f%% of errors beyond the loss scale %.3g px (fires "
      "above 50%%); robust noise sigma %.3g px",
      100 * s.value, in.loss_scale, sigma);
  s.cause =
      "the robust loss bends inside the noise: good observations are "
      "down-weighted as if outliers, the estimate loses efficiency and "
      "sigma^2 (so the covariance) is biased";
  s.fix = Format("raise --loss-scale to about 2 sigma (%.3g px)", 2 * sigma);
  out->push_back(s);
}

// Scaled condition number of a symmetric block (held pivots included:
// they are 1 on a unit diagonal and do not change it).
double ScaledCondition(const Eigen::MatrixXd& m) {
  const Eigen::VectorXd d = m.diagonal().cwiseMax(1e-300).cwiseSqrt();
  const Eigen::MatrixXd scaled =
      d.cwiseInverse().asDiagonal() * m * d.cwiseInverse().asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled,
                                                     Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues().minCoeff();
  const double hi = eig.eigenvalues().maxCoeff();
  return lo > 0 ? hi / lo : std::numeric_limits<double>::infinity();
}

BaSymptom PoorCameras(const BaLayout& layout, NativeProblem& problem,
                      SchurSystem& system, ThreadPool& pool) {
  // Diagonal blocks of S at the solution; the points get a vanishing
  // relative damping so that a point seen once (singular V) eliminates.
  const int np = problem.num_points();
  std::vector<double> dp(3 * np);
  for (int i = 0; i < 3 * np; ++i) {
    dp[i] = 1e-9 * system.point_diagonal()[i] + 1e-300;
  }
  double worst = 0;
  ImageId worst_image = 0;
  if (system.Eliminate(
          dp.data(),
          [](const std::vector<double>& diag_u, double* d) {
            std::fill(d, d + diag_u.size(), 0.0);
          },
          /*form_s=*/false, pool)) {
    for (size_t i = 0; i < layout.pose_blocks().size(); ++i) {
      const int j = problem.pose_reduced_block(i);
      if (j < 0) continue;
      int stride;
      const double* d = system.diagonal_block(j, &stride);
      const int size = problem.blocks()[j].size;
      Eigen::MatrixXd m(size, size);
      for (int r = 0; r < size; ++r) {
        for (int c = 0; c < size; ++c) m(r, c) = d[r * stride + c];
      }
      const double cond = ScaledCondition(0.5 * (m + m.transpose()));
      if (cond > worst) {
        worst = cond;
        worst_image = layout.pose_blocks()[i].image_id;
      }
    }
  }
  BaSymptom out;
  out.name = "poorly-observed-cameras";
  out.value = worst;
  out.threshold = kMaxCameraCondition;
  out.present = worst > kMaxCameraCondition;
  out.measured = Format(
      "worst scaled condition of a camera's block of S "
      "%.3g (image %.0f; fires above %.0e)",
      worst, worst_image, kMaxCameraCondition);
  out.cause =
      "a camera sees few points, or points in a small part of its "
      "image or at nearly one depth: some combination of its "
      "parameters (e.g. focal length and distance) is unobserved";
  out.fix =
      "add observations spread over that image (more matches, longer "
      "tracks), hold its intrinsics (--refine-intrinsics none), or "
      "drop the image";
  return out;
}

BaSymptom PoorPoints(NativeProblem& problem, SchurSystem& system) {
  int poor = 0, variable = 0;
  for (int i = 0; i < problem.num_points(); ++i) {
    if (!problem.point_variable(i)) continue;
    ++variable;
    const Eigen::Map<const Eigen::Matrix3d> v(system.point_information(i));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(v,
                                                       Eigen::EigenvaluesOnly);
    const double lo = eig.eigenvalues()[0], hi = eig.eigenvalues()[2];
    if (!(lo > 0) || hi / lo > kMaxPointCondition) ++poor;
  }
  const double share = variable ? static_cast<double>(poor) / variable : 0.0;
  BaSymptom out;
  out.name = "poorly-triangulated-points";
  out.value = share;
  out.threshold = kMaxPoorPointShare;
  out.present = share > kMaxPoorPointShare;
  out.measured = Format(
      "%.1f%% of points with a triangulation angle under "
      "~0.1 deg (information condition above %.2g; fires "
      "above %.0f%%)",
      100 * share, kMaxPointCondition, 100 * kMaxPoorPointShare);
  out.cause =
      "short baselines: the cameras seeing those points are too close "
      "together for their distance (or the points are far away)";
  out.fix =
      "drop points seen under a small angle (filter by triangulation "
      "angle), add images with wider baselines";
  return out;
}

BaSymptom LargeUncertainty(const BaLayout& layout,
                           const std::map<ImageId, PoseUncertainty>& u) {
  std::vector<Eigen::Vector3d> centres;
  for (const PoseBlock& b : layout.pose_blocks()) {
    const RotationWithJacobian rot = AngleAxisRotation(b.data);
    centres.push_back(-rot.rotation.transpose() *
                      Eigen::Vector3d(b.data[3], b.data[4], b.data[5]));
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& c : centres) centroid += c;
  if (!centres.empty()) centroid /= centres.size();
  double spread2 = 0;
  for (const Eigen::Vector3d& c : centres)
    spread2 += (c - centroid).squaredNorm();
  const double spread =
      centres.empty() ? 0.0 : std::sqrt(spread2 / centres.size());
  double worst = 0;
  ImageId worst_image = 0;
  for (const auto& [id, pu] : u) {
    if (pu.position_std > worst) worst = pu.position_std, worst_image = id;
  }
  const double relative = spread > 0 ? worst / spread : 0.0;
  BaSymptom out;
  out.name = "large-uncertainty";
  out.value = relative;
  out.threshold = kMaxRelativePositionStd;
  out.present = relative > kMaxRelativePositionStd;
  out.measured = Format(
      "largest camera position std %.3g (image %.0f) is "
      "%.2f%% of the cameras' spread (fires above 1%%)",
      worst, worst_image, 100 * relative);
  out.cause =
      "a poorly observed camera (see poorly-observed-cameras), points "
      "too far for the baseline (see poorly-triangulated-points), a "
      "chain of images with little overlap, or a weakly fixed gauge";
  out.fix =
      "add overlapping images or matches for that camera, widen the "
      "baseline, hold two well-observed cameras fixed";
  return out;
}

BaSymptom SlowSolve(const SchurSystem& system, const DiagnosisInput& in) {
  const double nb = system.pattern().num_blocks();
  const double fill = system.pattern().BlockFill();
  BaSymptom out;
  out.name = "slow-solve";
  out.value = fill;
  out.threshold = kDenseMinBlockFill;
  out.present = in.solver == LinearSolver::kDenseSchur &&
                nb > kMinBlocksForSlowSolve && fill < kDenseMinBlockFill;
  out.measured = std::string(ToString(in.solver)) +
                 Format(
                     " solve on S with %.0f blocks, %.1f%% of them "
                     "nonzero (fires for dense below 30%%)",
                     nb, 100 * fill);
  out.cause =
      "a dense factorisation of a sparse reduced camera system: its "
      "cost grows with the cube of the cameras whatever the sparsity";
  out.fix =
      "use --solver sparse-schur (or auto), or iterative-schur for "
      "thousands of cameras";
  return out;
}

}  // namespace

DiagnosisInput MakeDiagnosisInput(const BundleAdjustmentOptions& options,
                                  LinearSolver solver,
                                  const BundleAdjustmentSummary& summary,
                                  bool hit_min_radius) {
  DiagnosisInput in;
  in.steps = summary.steps;
  in.hit_min_radius = hit_min_radius;
  in.solver = solver;
  in.loss = options.loss;
  in.loss_scale = options.loss_scale;
  in.uncertainty = &summary.uncertainty;
  return in;
}

std::vector<BaSymptom> DiagnoseBundle(const BaLayout& layout,
                                      NativeProblem& problem,
                                      SchurSystem& system, ThreadPool& pool,
                                      const DiagnosisInput& input) {
  std::vector<BaSymptom> out;
  out.push_back(Divergence(input));
  OutlierSymptoms(problem.SquaredErrors(pool), input, &out);
  out.push_back(PoorCameras(layout, problem, system, pool));
  out.push_back(PoorPoints(problem, system));
  if (input.uncertainty && !input.uncertainty->empty()) {
    out.push_back(LargeUncertainty(layout, *input.uncertainty));
  }
  out.push_back(SlowSolve(system, input));
  return out;
}

std::vector<BaSymptom> DiagnoseSolution(const BundleAdjustmentOptions& options,
                                        LinearSolver solver,
                                        const BundleAdjustmentSummary& summary,
                                        bool hit_min_radius, BaLayout* layout) {
  ThreadPool pool(options.num_threads);
  NativeProblem problem(layout, options.loss, options.loss_scale);
  SchurSystem system(&problem);
  double cost = 0;
  if (!problem.Evaluate(problem.cameras(), problem.points(), true, pool,
                        &cost)) {
    return {};
  }
  system.ComputeGradient(pool);
  return DiagnoseBundle(
      *layout, problem, system, pool,
      MakeDiagnosisInput(options, solver, summary, hit_min_radius));
}

}  // namespace vantage::internal
