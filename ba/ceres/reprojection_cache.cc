#include "ba/ceres/reprojection_cache.h"

#include <algorithm>
#include <cstring>

#include "pipeline/base/parallel_for.h"

namespace vantage::internal {

namespace {

// Below this many observations per thread, starting threads costs more
// than it saves (the mapper's pose-only and local adjustments).
constexpr size_t kMinObservationsPerThread = 2048;

// Sizes of the cost function's parameter blocks; returns how many.
int BlockSizes(CameraModelId model, CostLayout layout, int sizes[3]) {
  const int n = ModelInfo(model).num_params;
  if (layout == CostLayout::kMerged) {
    sizes[0] = 6 + n, sizes[1] = 3;
    return 2;
  }
  sizes[0] = 6, sizes[1] = n, sizes[2] = 3;
  return 3;
}

// Doubles of Jacobian stored after the 2 residuals: one row-major 2 x size
// block per parameter block, as Ceres wants them (the same total for
// either layout).
int JacobianSize(CameraModelId model) {
  return 2 * (6 + ModelInfo(model).num_params) + 2 * 3;
}

// Residual and (optionally) Jacobians of one entry into `out`, in the
// cache's layout.
bool EvaluateInto(const ReprojectionCache::Entry& e, bool jacobians,
                  double* out) {
  int sizes[3];
  const int count = BlockSizes(e.model, e.layout, sizes);
  double* blocks[3];
  double* next = out + 2;
  for (int b = 0; b < count; ++b) {
    blocks[b] = next;
    next += 2 * sizes[b];
  }
  return EvaluateReprojectionBlocks(e.model, e.layout, e.blocks, e.observed,
                                    out, jacobians ? blocks : nullptr);
}

// What Ceres sees: the blocks' sizes, and values copied out of the cache.
class CachedReprojectionCost : public ceres::CostFunction {
 public:
  CachedReprojectionCost(const ReprojectionCache* cache, size_t index)
      : cache_(cache), index_(index) {
    const ReprojectionCache::Entry& e = cache->entry(index);
    int sizes[3];
    const int count = BlockSizes(e.model, e.layout, sizes);
    set_num_residuals(2);
    mutable_parameter_block_sizes()->assign(sizes, sizes + count);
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
    const double* j = values + 2;
    const std::vector<int32_t>& sizes = parameter_block_sizes();
    for (size_t b = 0; b < sizes.size(); ++b) {
      if (jacobians[b]) {
        std::memcpy(jacobians[b], j, 2 * sizes[b] * sizeof(double));
      }
      j += 2 * sizes[b];
    }
    return true;
  }

 private:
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
  e.blocks[0] = camera;
  e.blocks[1] = layout == CostLayout::kMerged ? point : intrinsics;
  e.blocks[2] = layout == CostLayout::kMerged ? nullptr : point;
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

  // One contiguous chunk per thread (each entry's values are its own, so
  // the chunking changes no result).
  const size_t n = entries_.size();
  const size_t threads = std::clamp<size_t>(n / kMinObservationsPerThread, 1,
                                            static_cast<size_t>(num_threads_));
  ParallelForSlices(n, static_cast<int>(threads),
                    [&](size_t begin, size_t end) {
                      EvaluateRange(begin, end, evaluate_jacobians);
                    });
  have_residuals_ = true;
  have_jacobians_ = evaluate_jacobians;
}

}  // namespace vantage::internal
