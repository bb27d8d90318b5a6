// Some of OpenCV's estimators draw from cv::theRNG() besides the seed their
// UsacParams carry (measured: the mapper's calls moved its state). That
// generator is per thread and lives as long as the process, so a result
// would depend on what the process ran before: a first run and a resumed
// one, or two mappings in one run, would differ. Within the scope of one
// of these objects the generator starts from the given seed, and its state
// is restored afterwards.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>

namespace vantage::internal {

class SeededOpenCvRng {
 public:
  explicit SeededOpenCvRng(uint64_t seed) : saved_(cv::theRNG().state) {
    // The +1: seed 0 must not give the state zero, with which the
    // generator would return zeros forever.
    cv::theRNG().state = seed * 0x9e3779b97f4a7c15ull + 1;
  }
  ~SeededOpenCvRng() { cv::theRNG().state = saved_; }
  SeededOpenCvRng(const SeededOpenCvRng&) = delete;
  SeededOpenCvRng& operator=(const SeededOpenCvRng&) = delete;

 private:
  uint64_t saved_;
};

}  // namespace vantage::internal
