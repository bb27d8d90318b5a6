#include "datasets/evaluation.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "pipeline/base/median.h"

namespace vantage {

std::map<std::string, Pose> RegisteredPosesByName(const Reconstruction& model) {
  std::map<std::string, Pose> poses;
  for (const auto& [id, image] : model.images()) {
    if (image.registered) poses.emplace(image.name, image.pose);
  }
  return poses;
}

std::optional<PoseEvaluation> EvaluatePoses(
    const std::map<std::string, Pose>& estimated,
    const std::map<std::string, GroundTruthPose>& truth) {
  std::vector<std::string> common;
  PoseEvaluation out;
  for (const auto& [name, gt] : truth) {
    if (estimated.count(name)) {
      common.push_back(name);
    } else {
      out.missing.push_back(name);
    }
  }
  if (common.size() < 3) return std::nullopt;
  Eigen::Matrix3Xd src(3, common.size()), dst(3, common.size());
  for (size_t i = 0; i < common.size(); ++i) {
    src.col(i) = estimated.at(common[i]).Center();
    dst.col(i) = truth.at(common[i]).center;
  }
  const Eigen::Matrix4d sim = Eigen::umeyama(src, dst, true);
  const Eigen::Matrix3d sr = sim.topLeftCorner<3, 3>();
  out.scale = std::cbrt(sr.determinant());
  out.similarity = sim;
  // Rotation errors use the rotation that best aligns the orientations
  // (chordal mean of R_gt^T R_est): it stays defined when the centres are
  // nearly collinear, where the similarity's rotation is not.
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const std::string& name : common) {
    sum += truth.at(name).world_to_camera.transpose() *
           estimated.at(name).Rotation();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d align_r = svd.matrixU() * svd.matrixV().transpose();
  if (align_r.determinant() < 0) {
    Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
    flip(2, 2) = -1;
    align_r = svd.matrixU() * flip * svd.matrixV().transpose();
  }
  // align_r maps estimated world directions to true ones: R_est = R_gt A.

  std::vector<double> rot, pos;
  for (size_t i = 0; i < common.size(); ++i) {
    const Pose& est = estimated.at(common[i]);
    const GroundTruthPose& gt = truth.at(common[i]);
    const Eigen::Vector3d c = (sim * src.col(i).homogeneous()).head<3>();
    // Estimated world-to-camera rotation expressed in the true world frame.
    const Eigen::Matrix3d r = est.Rotation() * align_r.transpose();
    const Eigen::AngleAxisd diff(r * gt.world_to_camera.transpose());
    ImagePoseError e;
    e.name = common[i];
    e.rotation_deg = std::abs(diff.angle()) * 180.0 / M_PI;
    e.position = (c - gt.center).norm();
    rot.push_back(e.rotation_deg);
    pos.push_back(e.position);
    out.images.push_back(e);
  }
  out.median_rotation_deg = Median(rot);
  out.max_rotation_deg = *std::max_element(rot.begin(), rot.end());
  out.median_position = Median(pos);
  out.max_position = *std::max_element(pos.begin(), pos.end());
  for (size_t i = 0; i < common.size(); ++i) {
    for (size_t j = i + 1; j < common.size(); ++j) {
      out.scene_extent =
          std::max(out.scene_extent, (dst.col(i) - dst.col(j)).norm());
    }
  }
  return out;
}

}  // namespace vantage
