#include "io/workspace/workspace_blobs.h"

#include <cstring>

#include "pipeline/base/error.h"

// The layouts are little-endian and the copies below are plain memcpy.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "workspace blobs are little-endian; add byte swaps here");

namespace vantage::io_internal {
namespace {

void CheckSize(std::string_view blob, int64_t rows, size_t row_bytes,
               const BlobSource& source) {
  if (rows < 0 || blob.size() != static_cast<size_t>(rows) * row_bytes) {
    throw InputError(source.database + ": " + source.table + " of " +
                     std::to_string(source.row_id) + ": blob has " +
                     std::to_string(blob.size()) + " bytes for " +
                     std::to_string(rows) + " rows of " +
                     std::to_string(row_bytes) + " (corrupt workspace)");
  }
}

}  // namespace

std::string EncodeKeypoints(const std::vector<Keypoint>& keypoints) {
  std::string blob(keypoints.size() * kKeypointBytes, '\0');
  char* out = blob.data();
  for (const Keypoint& k : keypoints) {
    const float values[4] = {k.x, k.y, k.scale, k.orientation};
    std::memcpy(out, values, sizeof(values));
    std::memcpy(out + 16, k.color.data(), 3);
    out += kKeypointBytes;
  }
  return blob;
}

std::vector<Keypoint> DecodeKeypoints(std::string_view blob, int64_t rows,
                                      const BlobSource& source) {
  CheckSize(blob, rows, kKeypointBytes, source);
  std::vector<Keypoint> keypoints(static_cast<size_t>(rows));
  const char* in = blob.data();
  for (Keypoint& k : keypoints) {
    float values[4];
    std::memcpy(values, in, sizeof(values));
    k.x = values[0];
    k.y = values[1];
    k.scale = values[2];
    k.orientation = values[3];
    std::memcpy(k.color.data(), in + 16, 3);
    in += kKeypointBytes;
  }
  return keypoints;
}

std::string EncodeDescriptors(const Descriptors& descriptors) {
  if (descriptors.size() == 0) return std::string();
  return std::string(reinterpret_cast<const char*>(descriptors.data()),
                     static_cast<size_t>(descriptors.size()));
}

Descriptors DecodeDescriptors(std::string_view blob, int64_t rows,
                              const BlobSource& source) {
  CheckSize(blob, rows, kDescriptorBytes, source);
  Descriptors descriptors(rows, 128);
  if (!blob.empty()) std::memcpy(descriptors.data(), blob.data(), blob.size());
  return descriptors;
}

std::string EncodeMatches(const std::vector<FeatureMatch>& matches) {
  std::string blob(matches.size() * kMatchBytes, '\0');
  char* out = blob.data();
  for (const FeatureMatch& m : matches) {
    const uint32_t values[2] = {m.idx1, m.idx2};
    std::memcpy(out, values, sizeof(values));
    out += kMatchBytes;
  }
  return blob;
}

std::vector<FeatureMatch> DecodeMatches(std::string_view blob, int64_t rows,
                                        const BlobSource& source) {
  CheckSize(blob, rows, kMatchBytes, source);
  std::vector<FeatureMatch> matches(static_cast<size_t>(rows));
  const char* in = blob.data();
  for (FeatureMatch& m : matches) {
    uint32_t values[2];
    std::memcpy(values, in, sizeof(values));
    m.idx1 = values[0];
    m.idx2 = values[1];
    in += kMatchBytes;
  }
  return matches;
}

std::string EncodeFloats(const std::vector<float>& values) {
  return std::string(reinterpret_cast<const char*>(values.data()),
                     values.size() * sizeof(float));
}

std::vector<float> DecodeFloats(std::string_view blob, int64_t count,
                                const BlobSource& source) {
  CheckSize(blob, count, sizeof(float), source);
  std::vector<float> values(static_cast<size_t>(count));
  if (!blob.empty()) std::memcpy(values.data(), blob.data(), blob.size());
  return values;
}

std::string EncodeDoubles(const double* values, size_t count) {
  return std::string(reinterpret_cast<const char*>(values),
                     count * sizeof(double));
}

void DecodeDoubles(std::string_view blob, size_t count, double* values,
                   const BlobSource& source) {
  CheckSize(blob, static_cast<int64_t>(count), sizeof(double), source);
  std::memcpy(values, blob.data(), blob.size());
}

}  // namespace vantage::io_internal
