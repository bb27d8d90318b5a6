// Internal to ba/ceres: every reprojection residual of a problem evaluated
// in one pass on our own threads, just before Ceres asks for them, so that
// Ceres itself can run single-threaded.
//
// Why: Ceres 2.1 shares its threads between the evaluator and the Schur
// eliminator, and the eliminator locks a mutex per cell of the reduced
// camera system for every update. With 2 threads on this kind of machine
// (2 vCPUs), that made its linear solver no faster than with 1 thread, and
// 2x slower whenever the host placed the vCPUs far apart (Dubrovnik-16,
// sparse Schur: 1.5 s with 1 thread, 2.7-3.8 s with 2). The evaluation, the
// part that does scale, runs here on `num_threads` threads instead (the
// project's ParallelFor, pipeline/base/parallel_for.h), in contiguous chunks
// (no two threads write neighbouring entries).
#pragma once

#include <ceres/cost_function.h>
#include <ceres/evaluation_callback.h>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "ba/problem/reprojection_cost.h"
#include "pipeline/model/camera_model.h"

namespace vantage::internal {

// Threads Ceres gets for its own loops (its evaluator's copying and the
// linear solver) when the problem has a ReprojectionCache: see above.
constexpr int kCeresThreads = 1;

class ReprojectionCache : public ceres::EvaluationCallback {
 public:
  explicit ReprojectionCache(int num_threads);
  ~ReprojectionCache() override;

  // Registers one observation of `point` by the camera whose pose block is
  // `camera` (pose, then intrinsics when the layout is merged; `intrinsics`
  // is the separate block when split). Returns the cost function to add to
  // the problem with the same blocks; the problem owns it, this cache must
  // outlive the problem.
  ceres::CostFunction* AddObservation(CameraModelId model, CostLayout layout,
                                      const double* camera,
                                      const double* intrinsics,
                                      const double* point,
                                      const Eigen::Vector2d& observed);

  void PrepareForEvaluation(bool evaluate_jacobians,
                            bool new_evaluation_point) override;

  struct Entry {
    // The cost function's parameter blocks: (camera, point) when merged,
    // (pose, intrinsics, point) when split.
    const double* blocks[3];
    double observed[2];
    uint64_t offset;  // of the residual, then the Jacobians, in values_
    CameraModelId model;
    CostLayout layout;
    bool ok;  // projected (the point is not on the camera plane)
  };

  // For the cost functions: the entry and its values, or null if the cache
  // does not hold an evaluation with (when asked) Jacobians.
  const Entry& entry(size_t index) const { return entries_[index]; }
  const double* values(size_t index, bool with_jacobians) const;

 private:
  void EvaluateRange(size_t begin, size_t end, bool jacobians);

  int num_threads_;
  std::vector<Entry> entries_;
  std::vector<double> values_;
  bool have_residuals_ = false;
  bool have_jacobians_ = false;
};

}  // namespace vantage::internal
