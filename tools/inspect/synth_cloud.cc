// vantage_synth_cloud: writes a synthetic coloured cloud as binary PLY, for
// tools/bench-inspect (kept out of the user CLI). The points lie on a wavy
// terrain sampled on a jittered grid, with a little noise, coloured by
// height, plus a share of far outliers; the same seed gives the same file.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "io/ply/ply_io.h"
#include "pipeline/base/error.h"

int main(int argc, char** argv) {
  size_t points = 1'000'000;
  double outlier_share = 0.005;
  uint32_t seed = 1;
  std::string output;
  CLI::App app{"Write a synthetic coloured point cloud as PLY"};
  app.add_option("--points", points, "Number of points")
      ->check(CLI::PositiveNumber);
  app.add_option("--outliers", outlier_share, "Share of far outliers")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", seed, "Random seed");
  app.add_option("-o,--output", output, "PLY file to write")->required();
  CLI11_PARSE(app, argc, argv);

  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  vantage::PointCloud cloud;
  cloud.xyz.reserve(points);
  cloud.rgb.reserve(points);
  const size_t side = static_cast<size_t>(std::ceil(std::sqrt(points)));
  const float size = 100.0f;  // the terrain is size x size, spacing ~0.1
  const float step = size / side;
  for (size_t i = 0; i < points; ++i) {
    float x, y, z;
    if (unit(rng) < outlier_share) {
      x = size * (2 * unit(rng) - 0.5f);
      y = size * (2 * unit(rng) - 0.5f);
      z = size * (unit(rng) - 0.5f);
    } else {
      x = ((i % side) + unit(rng)) * step;
      y = ((i / side) + unit(rng)) * step;
      z = 3.0f * std::sin(x / 7.0f) * std::cos(y / 11.0f) + noise(rng);
    }
    cloud.xyz.emplace_back(x, y, z);
    const float t = std::clamp((z + 4.0f) / 8.0f, 0.0f, 1.0f);
    cloud.rgb.push_back({static_cast<uint8_t>(255 * t), 128,
                         static_cast<uint8_t>(255 * (1 - t))});
  }
  try {
    vantage::WritePly(cloud, output);
  } catch (const vantage::InputError& e) {
    std::cerr << "vantage_synth_cloud: error: " << e.what() << "\n";
    return 2;
  }
  std::cout << "wrote " << points << " points to " << output << "\n";
  return 0;
}
