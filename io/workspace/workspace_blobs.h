// Byte layouts of the workspace's blob columns, all little-endian:
//   keypoints    20 bytes a row: float32 x, y, scale, orientation; uint8 r,
//                g, b; one zero byte (keeps rows 4-byte aligned)
//   descriptors  128 bytes a row, as Descriptors holds them
//   matches      8 bytes a row: uint32 idx1, idx2
//   matrices     row-major float64 (9 for 3x3, 3 for a vector)
//   floats       float32 values (vocabulary words, global descriptors)
// Decoding checks the byte count against the stored row count and throws
// InputError naming the database, the table and the row. Private to io/.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/model/feature_types.h"

namespace vantage::io_internal {

// Where a blob came from, for error messages: "DB: keypoints of image 3".
struct BlobSource {
  const std::string& database;
  const char* table;
  int64_t row_id;
};

constexpr size_t kKeypointBytes = 20;
constexpr size_t kDescriptorBytes = 128;
constexpr size_t kMatchBytes = 8;

std::string EncodeKeypoints(const std::vector<Keypoint>& keypoints);
std::vector<Keypoint> DecodeKeypoints(std::string_view blob, int64_t rows,
                                      const BlobSource& source);

std::string EncodeDescriptors(const Descriptors& descriptors);
Descriptors DecodeDescriptors(std::string_view blob, int64_t rows,
                              const BlobSource& source);

std::string EncodeMatches(const std::vector<FeatureMatch>& matches);
std::vector<FeatureMatch> DecodeMatches(std::string_view blob, int64_t rows,
                                        const BlobSource& source);

// float32 values (retrieval's vocabulary and global descriptors).
std::string EncodeFloats(const std::vector<float>& values);
std::vector<float> DecodeFloats(std::string_view blob, int64_t count,
                                const BlobSource& source);

std::string EncodeDoubles(const double* values, size_t count);
// Fills `count` doubles; the blob must hold exactly that many.
void DecodeDoubles(std::string_view blob, size_t count, double* values,
                   const BlobSource& source);

template <int R, int C>
std::string EncodeMatrix(const Eigen::Matrix<double, R, C>& m) {
  const Eigen::Matrix<double, R, C, (C == 1 ? 0 : Eigen::RowMajor)> row_major =
      m;
  return EncodeDoubles(row_major.data(), R * C);
}

template <int R, int C>
Eigen::Matrix<double, R, C> DecodeMatrix(std::string_view blob,
                                         const BlobSource& source) {
  Eigen::Matrix<double, R, C, (C == 1 ? 0 : Eigen::RowMajor)> row_major;
  DecodeDoubles(blob, R * C, row_major.data(), source);
  return row_major;
}

}  // namespace vantage::io_internal
