// Internal to ba/native: the Levenberg-Marquardt damping rule, Ceres'
// trust-region form (LevenbergMarquardtStrategy) rather than Nielsen's, so
// that iteration counts and costs compare one to one with Ceres. The
// damping multiplier lambda is 1 / radius:
//   accepted step, gain ratio rho:  radius /= max(1/3, 1 - (2 rho - 1)^3),
//                                   at most kMaxRadius (lambda's floor);
//   rejected (or invalid) step:     radius /= f, then f *= 2 (f = 2 after
//                                   an accepted step);
//   radius at or below kMinRadius:  lambda at its ceiling, the loop stops.
#pragma once

#include <algorithm>

namespace vantage::internal {

class TrustRegion {
 public:
  // Ceres' defaults (initial_trust_region_radius, max_trust_region_radius,
  // min_trust_region_radius).
  static constexpr double kInitialRadius = 1e4;
  static constexpr double kMaxRadius = 1e16;
  static constexpr double kMinRadius = 1e-32;

  double radius() const { return radius_; }
  double lambda() const { return 1.0 / radius_; }
  bool at_ceiling() const { return radius_ <= kMinRadius; }

  void Accept(double gain_ratio) {
    const double q = 2.0 * gain_ratio - 1.0;
    radius_ =
        std::min(kMaxRadius, radius_ / std::max(1.0 / 3.0, 1.0 - q * q * q));
    decrease_factor_ = 2.0;
  }
  void Reject() {
    radius_ /= decrease_factor_;
    decrease_factor_ *= 2.0;
  }

 private:
  double radius_ = kInitialRadius;
  double decrease_factor_ = 2.0;
};

}  // namespace vantage::internal
