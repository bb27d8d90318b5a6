#include "ba/reprojection_cache.h"

#include <algorithm>
#include <cstring>
#include <thread>

namespace vantage::internal {

namespace {

// Below this many observations, starting threads costs more than it saves
// (the mapper's pose-only and local adjustments).
constexpr size_t kMinObservationsPerThread = 2048;

int NumIntrinsics(CameraModelId model) { return ModelInfo(model).num_params; }

// Doubles of Jacobian stored after the 2 residuals: the camera block (pose
// and intrinsics interleaved when merged), the intrinsics block when split,
// then the point block, each row-major as Ceres wants them.
int JacobianSize(CameraModelId model) {
  return 2 * (6 + NumIntrinsics(model)) + 2 * 3;
}

// Residual and (optionally) Jacobians of one entry into `out`, in the
// cache's layout.
bool EvaluateInto(const ReprojectionCache::Entry& e, bool jacobians,
                  double* out) {
  const int n = NumIntrinsics(e.model);
  if (!jacobians) {
    return EvaluateReprojection(e.model, e.camera, e.intrinsics, e.point,
                                e.observed, out, nullptr, nullptr, nullptr);
  }
  double* j_point = out + 2 + 2 * (6 + n);
  if (e.layout == CostLayout::kSplit) {
    return EvaluateReprojection(e.model, e.camera, e.intrinsics, e.point,
                                e.observed, out, out + 2, out + 14, j_point);
  }
  double j_pose[12], j_intr[10];
  if (!EvaluateReprojection(e.model, e.camera, e.intrinsics, e.point,
                            e.observed, out, j_pose, j_intr, j_point)) {
    return false;
  }
  double* j_camera = out + 2;
  for (int r = 0; r < 2; ++r) {
    std::memcpy(j_camera + r * (6 + n), j_pose + r * 6, 6 * sizeof(double));
    std::memcpy(j_camera + r * (6 + n) + 6, j_intr + r * n, n * sizeof(double));
  }
  return true;
}

// What Ceres sees: the blocks' sizes, and values copied out of the cache.
class CachedReprojectionCost : public ceres::CostFunction {
 public:
  CachedReprojectionCost(const ReprojectionCache* cache, size_t index)
      : cache_(cache), index_(index) {
    const ReprojectionCache::Entry& e = cache->entry(index);
    const int n = NumIntrinsics(e.model);
    set_num_residuals(2);
    if (e.layout == CostLayout::kMerged) {
      *mutable_parameter_block_sizes() = {6 + n, 3};
    } else {
      *mutable_parameter_block_sizes() = {6, n, 3};
    }
  }

  bool Evaluate(double const* const* /*parameters*/, double* residuals,
                double** jacobians) const override {
    const ReprojectionCache::Entry& e = cache_->entry(index_);
    const double* values = cache_->values(index_, jacobians != nullptr);
    double scratch[2 + 2 * (6 + 5) + 6];
    if (values == nullptr) {
      // Called outside a prepared evaluation (Ceres does not, but
      // Problem::EvaluateResidualBlock may): evaluate this one here.
      if (!EvaluateInto(e, jacobians != nullptr, scratch)) return false;
      values = scratch;
    } else if (!e.ok) {
      return false;
    }
    residuals[0] = values[0];
    residuals[1] = values[1];
    if (jacobians == nullptr) return true;
    const int n = NumIntrinsics(e.model);
    const double* j = values + 2;
    if (e.layout == CostLayout::kMerged) {
      Copy(j, 2 * (6 + n), jacobians[0]);
      Copy(j + 2 * (6 + n), 6, jacobians[1]);
    } else {
      Copy(j, 12, jacobians[0]);
      Copy(j + 12, 2 * n, jacobians[1]);
      Copy(j + 12 + 2 * n, 6, jacobians[2]);
    }
    return true;
  }

 private:
  static void Copy(const double* from, int count, double* to) {
    if (to) std::memcpy(to, from, count * sizeof(double));
  }

  const ReprojectionCache* cache_;
  size_t index_;
};

}  // namespace

ReprojectionCache::ReprojectionCache(int num_threads)
    : num_threads_(std::max(1, num_threads)) {}

ReprojectionCache::~ReprojectionCache() = default;

ceres::CostFunction* ReprojectionCache::AddObservation(
    CameraModelId model, CostLayout layout, const double* camera,
    const double* intrinsics, const double* point,
    const Eigen::Vector2d& observed) {
  Entry e;
  e.camera = camera;
  e.intrinsics = layout == CostLayout::kMerged ? camera + 6 : intrinsics;
  e.point = point;
  e.observed[0] = observed.x();
  e.observed[1] = observed.y();
  e.offset = entries_.empty() ? 0
                              : entries_.back().offset + 2 +
                                    JacobianSize(entries_.back().model);
  e.model = model;
  e.layout = layout;
  e.ok = false;
  entries_.push_back(e);
  have_residuals_ = have_jacobians_ = false;
  return new CachedReprojectionCost(this, entries_.size() - 1);
}

const double* ReprojectionCache::values(size_t index,
                                        bool with_jacobians) const {
  if (!have_residuals_ || (with_jacobians && !have_jacobians_)) return nullptr;
  return values_.data() + entries_[index].offset;
}

void ReprojectionCache::EvaluateRange(size_t begin, size_t end,
                                      bool jacobians) {
  for (size_t i = begin; i < end; ++i) {
    Entry& e = entries_[i];
    e.ok = EvaluateInto(e, jacobians, values_.data() + e.offset);
  }
}

void ReprojectionCache::PrepareForEvaluation(bool evaluate_jacobians,
                                             bool new_evaluation_point) {
  if (!new_evaluation_point && have_residuals_ &&
      (have_jacobians_ || !evaluate_jacobians)) {
    return;  // the same point, and what is asked for is already here
  }
  if (entries_.empty()) return;
  const Entry& last = entries_.back();
  values_.resize(last.offset + 2 + JacobianSize(last.model));

  const size_t n = entries_.size();
  const size_t threads = std::clamp<size_t>(n / kMinObservationsPerThread, 1,
                                            static_cast<size_t>(num_threads_));
  std::vector<std::thread> workers;
  for (size_t t = 1; t < threads; ++t) {
    workers.emplace_back([this, t, n, threads, evaluate_jacobians] {
      EvaluateRange(n * t / threads, n * (t + 1) / threads, evaluate_jacobians);
    });
  }
  EvaluateRange(0, n / threads, evaluate_jacobians);
  for (std::thread& w : workers) w.join();
  have_residuals_ = true;
  have_jacobians_ = evaluate_jacobians;
}

}  // namespace vantage::internal
