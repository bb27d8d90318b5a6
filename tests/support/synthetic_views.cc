#include "tests/support/synthetic_views.h"

#include <Eigen/Core>
#include <algorithm>
#include <cstdlib>
#include <random>

namespace vantage::testing {
namespace {

// A RootSIFT-like descriptor: non-negative, most mass in a few bins.
void RandomDescriptor(std::mt19937& rng, Eigen::Ref<Eigen::VectorXf> out) {
  std::gamma_distribution<float> mass(0.5f, 1.0f);
  for (int b = 0; b < 128; ++b) out(b) = mass(rng);
  out *= 255.0f / std::max(1e-6f, out.maxCoeff());
}

}  // namespace

std::vector<Descriptors> MakeRingWorld(const RingWorldOptions& o) {
  std::mt19937 rng(o.seed);
  std::normal_distribution<float> noise(0, 8);  // a few grey levels
  const int window = static_cast<int>(o.points_per_scene * o.window);
  const int step = o.points_per_scene / o.images_per_scene;
  const int clutter = window / 4;
  std::vector<Descriptors> images;
  for (int s = 0; s < o.scenes; ++s) {
    Eigen::MatrixXf points(128, o.points_per_scene);
    for (int p = 0; p < o.points_per_scene; ++p) {
      RandomDescriptor(rng, points.col(p));
    }
    for (int i = 0; i < o.images_per_scene; ++i) {
      Descriptors d(window + clutter, 128);
      Eigen::VectorXf v(128);
      for (int r = 0; r < window + clutter; ++r) {
        if (r < window) {
          v = points.col((i * step + r) % o.points_per_scene);
          for (int b = 0; b < 128; ++b) v(b) += noise(rng);
        } else {
          RandomDescriptor(rng, v);
        }
        for (int b = 0; b < 128; ++b) {
          d(r, b) = static_cast<uint8_t>(std::clamp(v(b), 0.0f, 255.0f) + 0.5f);
        }
      }
      images.push_back(std::move(d));
    }
  }
  return images;
}

int RingDistance(const RingWorldOptions& o, int a, int b) {
  if (a / o.images_per_scene != b / o.images_per_scene) return -1;
  const int ring = std::abs(a % o.images_per_scene - b % o.images_per_scene);
  return std::min(ring, o.images_per_scene - ring);
}

}  // namespace vantage::testing
