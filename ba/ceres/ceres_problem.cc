#include "ba/ceres/ceres_problem.h"

#include <ceres/manifold.h>
#include <ceres/ordered_groups.h>
#include <ceres/sized_cost_function.h>

#include "ba/ceres/reprojection_cache.h"

namespace vantage::internal {

namespace {

std::unique_ptr<ceres::LossFunction> MakeLoss(LossType type, double scale) {
  switch (type) {
    case LossType::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case LossType::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
    case LossType::kSquared:
      return nullptr;
  }
  return nullptr;
}

// Held coordinates as Ceres sees them: a constant block or a subset.
void HoldCoordinates(ceres::Problem* problem, double* data, int size,
                     bool constant, const std::vector<int>& held) {
  if (!problem->HasParameterBlock(data)) return;
  if (constant) {
    problem->SetParameterBlockConstant(data);
  } else if (!held.empty()) {
    problem->SetManifold(data, new ceres::SubsetManifold(size, held));
  }
}

// (xyz - X) / sigma: a point's measured position, in units of its
// standard deviation.
class PointPriorCost : public ceres::SizedCostFunction<3, 3> {
 public:
  explicit PointPriorCost(const PointPrior& prior) : prior_(prior) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double w = 1.0 / prior_.sigma;
    for (int k = 0; k < 3; ++k) {
      residuals[k] = w * (parameters[0][k] - prior_.xyz[k]);
    }
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (int i = 0; i < 9; ++i) jacobians[0][i] = (i % 4 == 0) ? w : 0.0;
    }
    return true;
  }

 private:
  PointPrior prior_;
};

}  // namespace

CeresProblem::CeresProblem(const BundleAdjustmentOptions& options,
                           BaLayout* layout,
                           const std::map<Point3DId, PointPrior>* priors)
    : layout_(layout),
      loss_(MakeLoss(options.loss, options.loss_scale)),
      cache_(std::make_unique<ReprojectionCache>(options.num_threads)) {
  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback = cache_.get();
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  problem_ = std::make_unique<ceres::Problem>(problem_options);

  // Residuals in the order of their points: Ceres evaluates them in that
  // order for the Schur solvers, so the cache is then read front to back.
  for (const LayoutObservation& o : layout_->observations()) {
    const PoseBlock& pose = layout_->pose_blocks()[o.pose_block];
    double* xyz = layout_->point_blocks()[o.point];
    double* intrinsics =
        pose.merged ? nullptr
                    : layout_->intrinsics_blocks()[o.intrinsics_block].data;
    ceres::CostFunction* cost =
        cache_->AddObservation(o.model, o.layout, pose.data, intrinsics, xyz,
                               Eigen::Vector2d(o.xy[0], o.xy[1]));
    const bool keep = priors != nullptr && !priors->empty();
    const ceres::ResidualBlockId id =
        pose.merged
            ? problem_->AddResidualBlock(cost, loss_.get(), pose.data, xyz)
            : problem_->AddResidualBlock(cost, loss_.get(), pose.data,
                                         intrinsics, xyz);
    if (keep) reprojection_blocks_.push_back(id);
  }
  if (priors != nullptr) {
    for (const auto& [id, prior] : *priors) {
      const int64_t block = layout_->PointBlockOf(id);
      if (block < 0) continue;  // not in the problem
      prior_blocks_.push_back(problem_->AddResidualBlock(
          new PointPriorCost(prior), nullptr, layout_->point_blocks()[block]));
    }
  }
  for (size_t i = 0; i < layout_->point_blocks().size(); ++i) {
    if (layout_->point_constant()[i]) {
      problem_->SetParameterBlockConstant(layout_->point_blocks()[i]);
    }
  }
  for (const IntrinsicsBlock& b : layout_->intrinsics_blocks()) {
    HoldCoordinates(problem_.get(), b.data, b.size, b.constant, b.held_indices);
  }
  for (const PoseBlock& b : layout_->pose_blocks()) {
    HoldCoordinates(problem_.get(), b.data, b.size, b.constant, b.held_indices);
  }
}

CeresProblem::~CeresProblem() = default;

std::shared_ptr<ceres::ParameterBlockOrdering> CeresProblem::SchurOrdering()
    const {
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (double* p : layout_->point_blocks()) ordering->AddElementToGroup(p, 0);
  for (const PoseBlock& b : layout_->pose_blocks()) {
    if (problem_->HasParameterBlock(b.data)) {
      ordering->AddElementToGroup(b.data, 1);
    }
  }
  for (const IntrinsicsBlock& b : layout_->intrinsics_blocks()) {
    if (problem_->HasParameterBlock(b.data)) {
      ordering->AddElementToGroup(b.data, 1);
    }
  }
  return ordering;
}

}  // namespace vantage::internal
