#include "ba/problem/ba_layout.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace vantage::internal {

namespace {

// Intrinsic parameter indices held constant under a refinement mode.
std::vector<int> HeldIntrinsics(CameraModelId model,
                                IntrinsicsRefinement refine) {
  const CameraModelInfo& info = ModelInfo(model);
  std::set<int> free;
  switch (refine) {
    case IntrinsicsRefinement::kNone:
      break;
    case IntrinsicsRefinement::kFocal:
      free.insert(info.focal_indices.begin(), info.focal_indices.end());
      break;
    case IntrinsicsRefinement::kFocalAndDistortion:
      free.insert(info.focal_indices.begin(), info.focal_indices.end());
      free.insert(info.distortion_indices.begin(),
                  info.distortion_indices.end());
      break;
    case IntrinsicsRefinement::kAll:
      for (int i = 0; i < info.num_params; ++i) free.insert(i);
      break;
  }
  std::vector<int> held;
  for (int i = 0; i < info.num_params; ++i) {
    if (!free.count(i)) held.push_back(i);
  }
  return held;
}

}  // namespace

BaLayout::BaLayout(const BundleAdjustmentConfig& config,
                   const BundleAdjustmentOptions& options,
                   Reconstruction* reconstruction)
    : reconstruction_(reconstruction) {
  AddImages(config, options);
  FixGauge(config);
  NormaliseHeldIndices();
}

void BaLayout::AddImages(const BundleAdjustmentConfig& config,
                         const BundleAdjustmentOptions& options) {
  auto& images = reconstruction_->mutable_images();
  auto& cameras = reconstruction_->mutable_cameras();

  std::vector<Image*> chosen;
  for (auto& [id, image] : images) {
    const bool wanted =
        config.images.empty() ? image.registered : config.images.count(id) > 0;
    if (wanted) chosen.push_back(&image);
  }
  std::map<CameraId, int> images_per_camera;
  for (const Image* image : chosen) ++images_per_camera[image->camera_id];

  // Intrinsics: one block per camera, merged into the pose block when the
  // camera serves a single image and some of it is refined.
  std::map<CameraId, std::vector<int>> held_intrinsics;
  std::map<CameraId, bool> shared;
  std::map<CameraId, int32_t> intrinsics_index;
  for (const auto& [camera_id, count] : images_per_camera) {
    Camera& camera = cameras.at(camera_id);
    std::vector<int> held =
        config.constant_cameras.count(camera_id)
            ? HeldIntrinsics(camera.model, IntrinsicsRefinement::kNone)
            : HeldIntrinsics(camera.model, options.refine_intrinsics);
    const bool all_held =
        static_cast<int>(held.size()) == ModelInfo(camera.model).num_params;
    held_intrinsics[camera_id] = held;
    if (count == 1 && !all_held) continue;  // merged below
    IntrinsicsBlock block;
    block.camera_id = camera_id;
    block.size = static_cast<int>(camera.params.size());
    block.constant = all_held;
    if (!all_held) block.held_indices = held;
    intrinsics_index[camera_id] =
        static_cast<int32_t>(intrinsics_blocks_.size());
    intrinsics_blocks_.push_back(block);
    shared[camera_id] = true;
  }

  for (Image* image : chosen) {
    pose_blocks_.push_back(
        MakePoseBlock(*image, config, shared, held_intrinsics));
  }
  LayOutCameraBlocks();
  LayOutPoints(chosen, config.points);

  // Observations in the order of their points, then of their images.
  for (size_t b = 0; b < chosen.size(); ++b) {
    const Camera& camera = cameras.at(chosen[b]->camera_id);
    const bool merged = pose_blocks_[b].merged;
    for (const Observation& obs : chosen[b]->observations) {
      const int64_t k = lookup_->Find(obs.point3d_id);
      if (k < 0 || slot_of_lookup_[k] < 0) continue;  // no point, not chosen
      LayoutObservation o;
      o.pose_block = static_cast<uint32_t>(b);
      o.intrinsics_block = merged ? -1 : intrinsics_index.at(camera.camera_id);
      o.point = static_cast<uint32_t>(slot_of_lookup_[k]);
      o.model = camera.model;
      o.layout = merged ? CostLayout::kMerged : CostLayout::kSplit;
      o.xy[0] = obs.xy.x();
      o.xy[1] = obs.xy.y();
      observations_.push_back(o);
      pose_blocks_[b].used = true;
      if (!merged) intrinsics_blocks_[o.intrinsics_block].used = true;
    }
  }
  // Grouped by point, each point's in image order: a stable counting sort
  // (what std::stable_sort by point gives, in linear time: it was a third
  // of laying out bonsai's 650k observations).
  std::vector<size_t> next(point_ids_.size() + 1, 0);
  for (const LayoutObservation& o : observations_) ++next[o.point + 1];
  for (size_t i = 1; i < next.size(); ++i) next[i] += next[i - 1];
  std::vector<LayoutObservation> by_point(observations_.size());
  for (const LayoutObservation& o : observations_)
    by_point[next[o.point]++] = o;
  observations_.swap(by_point);
  point_constant_.assign(point_ids_.size(), false);
  for (size_t i = 0; i < point_ids_.size(); ++i) {
    point_constant_[i] = config.constant_points.count(point_ids_[i]) > 0;
  }
}

PoseBlock BaLayout::MakePoseBlock(
    Image& image, const BundleAdjustmentConfig& config,
    const std::map<CameraId, bool>& shared,
    const std::map<CameraId, std::vector<int>>& held_intrinsics) {
  Camera& camera = reconstruction_->mutable_cameras().at(image.camera_id);
  PoseBlock block;
  block.image_id = image.image_id;
  block.camera_id = camera.camera_id;
  block.constant = config.constant_poses.count(image.image_id) > 0;
  if (shared.count(camera.camera_id)) return block;
  // One camera for this image alone: pose and intrinsics in one block.
  block.merged = true;
  block.size = 6 + static_cast<int>(camera.params.size());
  if (block.constant) {
    for (int i = 0; i < 6; ++i) block.held_indices.push_back(i);
  }
  for (int i : held_intrinsics.at(camera.camera_id)) {
    block.held_indices.push_back(6 + i);
  }
  block.constant = false;  // intrinsics are partly free by construction
  return block;
}

// Blocks copied into one buffer in image-id order make the reduced camera
// system, and with it every floating-point sum, the same from run to run
// (heap addresses of the reconstruction's own storage are not; Ceres orders
// blocks by address within an elimination group).
void BaLayout::LayOutCameraBlocks() {
  size_t total = 0;
  for (const PoseBlock& b : pose_blocks_) total += b.size;
  for (const IntrinsicsBlock& b : intrinsics_blocks_) total += b.size;
  camera_storage_.reset(new double[total]);
  num_camera_values_ = static_cast<int64_t>(total);
  double* next = camera_storage_.get();
  const auto& images = reconstruction_->images();
  const auto& cameras = reconstruction_->cameras();
  for (PoseBlock& b : pose_blocks_) {
    b.data = next;
    std::memcpy(next, images.at(b.image_id).pose.params.data(),
                6 * sizeof(double));
    if (b.merged) {
      const auto& params = cameras.at(b.camera_id).params;
      std::memcpy(next + 6, params.data(), params.size() * sizeof(double));
    }
    next += b.size;
  }
  for (IntrinsicsBlock& b : intrinsics_blocks_) {
    b.data = next;
    std::memcpy(next, cameras.at(b.camera_id).params.data(),
                b.size * sizeof(double));
    next += b.size;
  }
}

PointLookup::PointLookup(std::map<Point3DId, Point3D>& points,
                         const std::vector<Point3DId>& wanted) {
  ids_.reserve(wanted.size());
  ptrs_.reserve(wanted.size());
  if (wanted.size() * 16 < points.size()) {
    // A few of many (a local window): a tree search each.
    for (Point3DId id : wanted) {
      const auto it = points.find(id);
      if (it == points.end()) continue;
      ids_.push_back(id);
      ptrs_.push_back(&it->second);
    }
  } else {
    // Most of them: one walk of the tree beside the sorted list.
    auto w = wanted.begin();
    for (auto& [id, point] : points) {
      while (w != wanted.end() && *w < id) ++w;
      if (w == wanted.end()) break;
      if (*w != id) continue;
      ids_.push_back(id);
      ptrs_.push_back(&point);
    }
  }
  // Ids from 1..N (BAL, and most reconstructions): a direct table, when at
  // most about half its entries would be unused (1,024 spare for small
  // sets).
  if (!ids_.empty() && ids_.back() < 2 * ids_.size() + 1024) {
    dense_.assign(ids_.back() + 1, -1);
    for (size_t k = 0; k < ids_.size(); ++k) {
      dense_[ids_[k]] = static_cast<int64_t>(k);
    }
  }
}

int64_t PointLookup::Find(Point3DId id) const {
  if (!dense_.empty()) return id < dense_.size() ? dense_[id] : -1;
  const auto it = std::lower_bound(ids_.begin(), ids_.end(), id);
  return it != ids_.end() && *it == id ? it - ids_.begin() : -1;
}

// Points stored in order of the images that see them: consecutive points
// update the same camera blocks of the reduced system, and memory is read
// in order. The reconstruction's points are a std::map: looked up through
// a flat index of the points the chosen images see (built by one tree
// walk, or a search each for a local window's few) instead of a tree
// search per observation. An index of every point of the model had made
// each local adjustment cost a walk over the whole model (synthetic street
// of 3,000 images, incremental: half of the mapping time).
void BaLayout::LayOutPoints(const std::vector<Image*>& chosen,
                            const std::set<Point3DId>& only) {
  // The points the chosen images observe (those of `only`, if given).
  std::vector<Point3DId> wanted;
  for (const Image* image : chosen) {
    for (const Observation& obs : image->observations) {
      if (obs.HasPoint3D() && (only.empty() || only.count(obs.point3d_id))) {
        wanted.push_back(obs.point3d_id);
      }
    }
  }
  std::sort(wanted.begin(), wanted.end());
  wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
  lookup_ =
      std::make_unique<PointLookup>(reconstruction_->mutable_points(), wanted);
  constexpr uint32_t kUnseen = std::numeric_limits<uint32_t>::max();
  std::vector<std::pair<uint32_t, uint32_t>> span(lookup_->size(),
                                                  {kUnseen, kUnseen});
  for (uint32_t b = 0; b < chosen.size(); ++b) {
    for (const Observation& obs : chosen[b]->observations) {
      const int64_t k = lookup_->Find(obs.point3d_id);
      if (k < 0) continue;  // no point, or not one of `only`
      if (span[k].first == kUnseen) span[k].first = b;
      span[k].second = b;
    }
  }
  std::vector<std::pair<std::pair<uint32_t, uint32_t>, int64_t>> order;
  for (size_t k = 0; k < span.size(); ++k) {
    if (span[k].first != kUnseen) order.emplace_back(span[k], k);
  }
  // Ties in map order, that is by id, as before.
  std::sort(order.begin(), order.end());

  point_storage_.reset(new double[3 * order.size()]);
  point_ids_.resize(order.size());
  point_ptr_.resize(order.size());
  point_blocks_.resize(order.size());
  slot_of_lookup_.assign(lookup_->size(), -1);
  for (size_t i = 0; i < order.size(); ++i) {
    const int64_t k = order[i].second;
    Point3D* point = lookup_->point(k);
    point_ids_[i] = lookup_->id(k);
    point_ptr_[i] = point;
    point_blocks_[i] = point_storage_.get() + 3 * i;
    std::memcpy(point_blocks_[i], point->xyz.data(), 3 * sizeof(double));
    slot_of_lookup_[k] = static_cast<int64_t>(i);
  }
}

void BaLayout::FixGauge(const BundleAdjustmentConfig& config) {
  if (config.gauge == GaugeFixing::kNone) return;
  auto pose_held = [](const PoseBlock& b) {
    return b.constant ||
           std::count_if(b.held_indices.begin(), b.held_indices.end(),
                         [](int i) { return i < 6; }) == 6;
  };
  int already_fixed = 0;
  for (const PoseBlock& b : pose_blocks_) already_fixed += pose_held(b);
  std::vector<PoseBlock*> free_blocks;
  for (PoseBlock& b : pose_blocks_) {
    if (!pose_held(b) && b.used) free_blocks.push_back(&b);
  }
  if (already_fixed >= 2 || free_blocks.empty()) return;
  size_t next = 0;
  if (already_fixed == 0) {
    PoseBlock* first = free_blocks[next++];
    if (first->merged) {
      for (int i = 0; i < 6; ++i) first->held_indices.push_back(i);
    } else {
      first->constant = true;
    }
  }
  if (next >= free_blocks.size() || config.gauge == GaugeFixing::kFirstImage) {
    return;
  }
  // Scale: hold the largest translation coordinate of the next image.
  PoseBlock* second = free_blocks[next];
  int largest = 3;
  for (int i = 4; i < 6; ++i) {
    if (std::abs(second->data[i]) > std::abs(second->data[largest])) {
      largest = i;
    }
  }
  second->held_indices.push_back(largest);
}

void BaLayout::NormaliseHeldIndices() {
  for (PoseBlock& b : pose_blocks_) {
    std::sort(b.held_indices.begin(), b.held_indices.end());
    b.held_indices.erase(
        std::unique(b.held_indices.begin(), b.held_indices.end()),
        b.held_indices.end());
    if (b.constant || static_cast<int>(b.held_indices.size()) == b.size) {
      b.constant = true;
      b.held_indices.clear();
    }
  }
}

void BaLayout::CopyBack() {
  for (size_t i = 0; i < point_ptr_.size(); ++i) {
    std::memcpy(point_ptr_[i]->xyz.data(), point_blocks_[i],
                3 * sizeof(double));
  }
  auto& images = reconstruction_->mutable_images();
  auto& cameras = reconstruction_->mutable_cameras();
  for (const PoseBlock& b : pose_blocks_) {
    std::memcpy(images.at(b.image_id).pose.params.data(), b.data,
                6 * sizeof(double));
    if (b.merged) {
      auto& params = cameras.at(b.camera_id).params;
      std::memcpy(params.data(), b.data + 6, params.size() * sizeof(double));
    }
  }
  for (const IntrinsicsBlock& b : intrinsics_blocks_) {
    std::memcpy(cameras.at(b.camera_id).params.data(), b.data,
                b.size * sizeof(double));
  }
}

int64_t BaLayout::PointBlockOf(Point3DId id) const {
  const int64_t k = lookup_->Find(id);
  return k < 0 ? -1 : slot_of_lookup_[k];
}

int BaLayout::num_variable_pose_blocks() const {
  int n = 0;
  for (const PoseBlock& b : pose_blocks_) n += b.used && !b.constant;
  return n;
}

const double* BaLayout::intrinsics_of(const LayoutObservation& o) const {
  if (o.intrinsics_block < 0) return pose_blocks_[o.pose_block].data + 6;
  return intrinsics_blocks_[o.intrinsics_block].data;
}

}  // namespace vantage::internal
