// Names, parsing and validation of the bundle adjustment options.
#include <sstream>

#include "ba/problem/bundle_adjustment_options.h"
#include "pipeline/base/error.h"

namespace vantage {

namespace {

template <typename Enum>
struct Spelling {
  Enum value;
  const char* name;
};

const Spelling<BaBackend> kBackends[] = {
    {BaBackend::kNative, "native"},
    {BaBackend::kCeres, "ceres"},
};
const Spelling<LinearSolver> kSolvers[] = {
    {LinearSolver::kAuto, "auto"},
    {LinearSolver::kDenseSchur, "dense-schur"},
    {LinearSolver::kSparseSchur, "sparse-schur"},
    {LinearSolver::kIterativeSchur, "iterative-schur"},
    {LinearSolver::kSparseCholesky, "sparse-cholesky"},
};
const Spelling<LossType> kLosses[] = {
    {LossType::kHuber, "huber"},
    {LossType::kCauchy, "cauchy"},
    {LossType::kSquared, "none"},
};
const Spelling<IntrinsicsRefinement> kRefinements[] = {
    {IntrinsicsRefinement::kNone, "none"},
    {IntrinsicsRefinement::kFocal, "focal"},
    {IntrinsicsRefinement::kFocalAndDistortion, "focal-distortion"},
    {IntrinsicsRefinement::kAll, "all"},
};

template <typename Enum, size_t N>
const char* NameOf(const Spelling<Enum> (&table)[N], Enum value) {
  for (const auto& s : table) {
    if (s.value == value) return s.name;
  }
  return "?";
}

template <typename Enum, size_t N>
Enum Parse(const Spelling<Enum> (&table)[N], const std::string& text,
           const char* what) {
  std::ostringstream accepted;
  for (const auto& s : table) {
    if (text == s.name) return s.value;
    accepted << (&s == table ? "" : ", ") << s.name;
  }
  throw InputError(std::string("unknown ") + what + " '" + text +
                   "' (expected one of: " + accepted.str() + ")");
}

}  // namespace

const char* ToString(BaBackend b) { return NameOf(kBackends, b); }
const char* ToString(LinearSolver s) { return NameOf(kSolvers, s); }
const char* ToString(LossType l) { return NameOf(kLosses, l); }
const char* ToString(IntrinsicsRefinement r) { return NameOf(kRefinements, r); }

BaBackend ParseBaBackend(const std::string& s) {
  return Parse(kBackends, s, "backend");
}
LinearSolver ParseLinearSolver(const std::string& s) {
  return Parse(kSolvers, s, "linear solver");
}
LossType ParseLossType(const std::string& s) {
  return Parse(kLosses, s, "loss");
}
IntrinsicsRefinement ParseIntrinsicsRefinement(const std::string& s) {
  return Parse(kRefinements, s, "intrinsics refinement");
}

std::string BundleAdjustmentOptions::Check() const {
  if (!(loss_scale > 0)) return "loss scale must be positive (pixels)";
  if (num_threads < 1) return "threads must be at least 1";
  if (max_iterations < 0) return "max iterations must be non-negative";
  if (!(function_tolerance >= 0) || !(gradient_tolerance >= 0) ||
      !(parameter_tolerance >= 0)) {
    return "tolerances must be non-negative";
  }
  if (auto_dense_schur_max_cameras < 0) {
    return "auto_dense_schur_max_cameras must be non-negative";
  }
  return "";
}

}  // namespace vantage
