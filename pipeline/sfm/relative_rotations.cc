#include "pipeline/sfm/relative_rotations.h"

#include <opencv2/calib3d.hpp>

#include <optional>
#include <unordered_map>

#include "pipeline/base/parallel_for.h"

namespace vantage {

namespace {

double MeanFocal(const Camera& camera) {
  return MeanFocalLength(camera.model, camera.params.data());
}

struct RelativePose {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;  // unit length
};

// The pose of an essential matrix fitted to the pair's inliers in
// normalised coordinates, if enough of them lie in front of both cameras.
std::optional<RelativePose> EstimatePose(
    const Camera& camera1, const Camera& camera2, const MapperImage& image1,
    const MapperImage& image2, const std::vector<FeatureMatch>& matches,
    double max_error_px, int min_inliers, uint32_t seed) {
  std::vector<cv::Point2d> p1, p2;
  for (const FeatureMatch& m : matches) {
    const Keypoint& a = image1.keypoints[m.idx1];
    const Keypoint& b = image2.keypoints[m.idx2];
    const Eigen::Vector2d na = PixelToNormalized(
        camera1.model, camera1.params.data(), Eigen::Vector2d(a.x, a.y));
    const Eigen::Vector2d nb = PixelToNormalized(
        camera2.model, camera2.params.data(), Eigen::Vector2d(b.x, b.y));
    p1.emplace_back(na.x(), na.y());
    p2.emplace_back(nb.x(), nb.y());
  }
  if (static_cast<int>(p1.size()) < min_inliers) return std::nullopt;
  cv::UsacParams usac;
  usac.threshold =
      max_error_px / (0.5 * (MeanFocal(camera1) + MeanFocal(camera2)));
  usac.confidence = 0.999;
  usac.maxIterations = 1000;
  usac.randomGeneratorState = static_cast<int>(seed);
  usac.isParallel = false;
  usac.sampler = cv::SAMPLING_UNIFORM;
  usac.score = cv::SCORE_METHOD_MSAC;
  usac.loMethod = cv::LOCAL_OPTIM_INNER_LO;
  const cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat mask, e, r, t;
  try {
    e = cv::findEssentialMat(p1, p2, k, k, cv::noArray(), cv::noArray(), mask,
                             usac);
    if (e.rows != 3 || e.cols != 3) return std::nullopt;
    if (cv::recoverPose(e, p1, p2, k, r, t, mask) < min_inliers) {
      return std::nullopt;
    }
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  RelativePose pose;
  for (int i = 0; i < 3; ++i) {
    pose.translation[i] = t.at<double>(i);
    for (int j = 0; j < 3; ++j) pose.rotation(i, j) = r.at<double>(i, j);
  }
  pose.translation.normalize();
  return pose;
}

// Per pair, its pose: verification's where it has one, else estimated
// (and `estimated` set); nullopt for unverified pairs and failures.
std::vector<std::optional<RelativePose>> PairPoses(
    const MapperInput& input, double max_error_px, int threads, uint32_t seed,
    std::vector<char>* estimated) {
  std::unordered_map<ImageId, const MapperImage*> images;
  for (const MapperImage& image : input.images) images[image.image_id] = &image;
  // Verification's own minimum: fewer inliers than a pair needs to be
  // believed do not give it a pose either.
  constexpr int kMinInliers = 15;
  const size_t n = input.pairs.size();
  std::vector<std::optional<RelativePose>> poses(n);
  estimated->assign(n, 0);
  // Each pair's RANSAC seed from its place among the matched pairs, so
  // that chained pairs, which are no edges, change no estimate.
  std::vector<uint32_t> place(n, 0);
  uint32_t matched = 0;
  for (size_t p = 0; p < n; ++p) {
    place[p] = matched;
    matched += (input.pairs[p].geometry.risks & kRiskChained) == 0;
  }
  ParallelFor(n, ThreadsFor(threads, n), [&](size_t p) {
    const MapperPair& pair = input.pairs[p];
    if (!IsVerified(pair.geometry.type)) return;
    if (pair.geometry.risks & kRiskChained) return;  // not an edge
    if (pair.geometry.has_relative_pose) {
      poses[p] = RelativePose{pair.geometry.R, pair.geometry.t};
      return;
    }
    const MapperImage& a = *images.at(pair.image_id1);
    const MapperImage& b = *images.at(pair.image_id2);
    poses[p] = EstimatePose(input.cameras.at(a.camera_id),
                            input.cameras.at(b.camera_id), a, b,
                            pair.geometry.inlier_matches, max_error_px,
                            kMinInliers, seed + place[p]);
    (*estimated)[p] = 1;
  });
  return poses;
}

}  // namespace

size_t EstimateMissingRelativePoses(MapperInput* input, double max_error_px,
                                    int threads, uint32_t seed) {
  std::vector<char> estimated;
  const auto poses = PairPoses(*input, max_error_px, threads, seed, &estimated);
  size_t set = 0;
  for (size_t p = 0; p < poses.size(); ++p) {
    if (!estimated[p] || !poses[p]) continue;
    TwoViewGeometry& g = input->pairs[p].geometry;
    g.R = poses[p]->rotation;
    g.t = poses[p]->translation;
    g.has_relative_pose = true;
    ++set;
  }
  return set;
}

ViewGraphEdges RelativeRotationsOf(const MapperInput& input,
                                   double max_error_px, int threads,
                                   uint32_t seed) {
  std::unordered_map<ImageId, const MapperImage*> images;
  for (const MapperImage& image : input.images) images[image.image_id] = &image;
  std::vector<char> estimated;
  const auto poses = PairPoses(input, max_error_px, threads, seed, &estimated);
  const size_t n = input.pairs.size();
  ViewGraphEdges edges;
  for (size_t p = 0; p < n; ++p) {
    const MapperPair& pair = input.pairs[p];
    if (!IsVerified(pair.geometry.type)) continue;
    if (pair.geometry.risks & kRiskChained) {
      ++edges.chained_left_out;
      continue;
    }
    if (!poses[p]) {
      ++edges.without_rotation;
      continue;
    }
    edges.estimated_here += estimated[p];
    RelativeRotation r;
    r.image1 = pair.image_id1;
    r.image2 = pair.image_id2;
    r.rotation = poses[p]->rotation;
    // A panorama's translation is noise (no baseline).
    if (pair.geometry.type != TwoViewGeometryType::kPanoramic) {
      r.translation = poses[p]->translation;
    }
    r.weight = static_cast<double>(pair.geometry.inlier_matches.size());
    edges.rotations.push_back(r);
    const Camera& c1 = input.cameras.at(images.at(pair.image_id1)->camera_id);
    const Camera& c2 = input.cameras.at(images.at(pair.image_id2)->camera_id);
    edges.focal_px.push_back(0.5 * (MeanFocal(c1) + MeanFocal(c2)));
  }
  return edges;
}

}  // namespace vantage
