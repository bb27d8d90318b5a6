#include "pipeline/stages/focal_check_stage.h"

#include <cstdio>
#include <map>
#include <set>
#include <unordered_map>

#include "pipeline/base/parallel_for.h"
#include "pipeline/base/stopwatch.h"
#include "pipeline/stages/camera_prior.h"
#include "pipeline/stages/focal_self_calibration.h"
#include "pipeline/stages/matching_stage.h"

namespace vantage {
namespace {

constexpr const char* kMetaKey = "focal_calibration";
// Pairs re-verified per transaction, as the matching stage batches them.
constexpr size_t kBatch = 32;

nlohmann::json ReadDecisions(WorkspaceDatabase& db) {
  const std::optional<std::string> text = db.ReadMeta(kMetaKey);
  if (!text) return nlohmann::json::object();
  try {
    nlohmann::json j = nlohmann::json::parse(*text);
    if (j.is_object()) return j;
  } catch (const nlohmann::json::exception&) {
  }
  return nlohmann::json::object();  // unreadable: redo the check
}

const std::vector<Keypoint>& KeypointsOf(
    WorkspaceDatabase& db, ImageId id,
    std::unordered_map<ImageId, std::vector<Keypoint>>* cache) {
  auto it = cache->find(id);
  if (it == cache->end()) it = cache->emplace(id, db.ReadKeypoints(id)).first;
  return it->second;
}

// The calibration input for `to_calibrate`, from every verified pair.
FocalCalibrationInput BuildInput(WorkspaceDatabase& db,
                                 const std::vector<WorkspaceCamera>& cameras,
                                 const std::map<ImageId, CameraId>& camera_of,
                                 const std::set<CameraId>& to_calibrate) {
  FocalCalibrationInput input;
  for (const WorkspaceCamera& c : cameras) {
    input.cameras[c.camera.camera_id] = c.camera;
    input.prior_known[c.camera.camera_id] = c.prior_focal_length;
  }
  input.to_calibrate = to_calibrate;
  const FocalCalibrationOptions defaults;
  std::unordered_map<ImageId, std::vector<Keypoint>> keypoints;
  for (const PairSummary& s : db.ReadPairSummaries()) {
    if (s.type != TwoViewGeometryType::kCalibrated &&
        s.type != TwoViewGeometryType::kUncalibrated) {
      continue;
    }
    const auto [a, b] = ImageIdsFromPairId(s.pair_id);
    const CameraId ca = camera_of.at(a), cb = camera_of.at(b);
    if (!to_calibrate.count(ca) && !to_calibrate.count(cb)) continue;
    const std::optional<TwoViewGeometry> g = db.ReadTwoViewGeometry(s.pair_id);
    if (!g) continue;
    FocalPair p;
    p.camera1 = ca;
    p.camera2 = cb;
    p.type = g->type;
    p.risks = g->risks;
    p.F = g->F;
    p.inliers = static_cast<int>(g->inlier_matches.size());
    if (p.inliers >= defaults.min_pair_inliers && !p.F.isZero()) {
      const std::vector<Keypoint>& k1 = KeypointsOf(db, a, &keypoints);
      const std::vector<Keypoint>& k2 = KeypointsOf(db, b, &keypoints);
      const int keep = std::min(p.inliers, defaults.max_inliers_per_pair);
      for (int k = 0; k < keep; ++k) {
        const FeatureMatch& m =
            g->inlier_matches[static_cast<size_t>(k) * p.inliers / keep];
        p.x1.emplace_back(k1[m.idx1].x, k1[m.idx1].y);
        p.x2.emplace_back(k2[m.idx2].x, k2[m.idx2].y);
      }
    }
    input.pairs.push_back(std::move(p));
  }
  return input;
}

nlohmann::json ToJson(const FocalEstimate& e) {
  return {{"prior_px", e.prior_px},
          {"prior_from_exif", e.prior_trusted},
          {"data_px", e.data_px},
          {"data_halves_px", {e.data_even_px, e.data_odd_px}},
          {"pairs_used", e.pairs_used},
          {"pairs_with_prior", e.pairs_with_prior},
          {"pairs_rejecting_prior", e.pairs_mismatched},
          {"sharpness", e.sharpness},
          {"decision", e.decision},
          {"replaced", e.replaced},
          {"reverified", !e.replaced}};
}

// Verifies again, with the calibrated cameras, every stored pair of the
// given cameras that has enough matches to be verified.
int Reverify(WorkspaceDatabase& db, const std::set<CameraId>& cameras,
             const std::map<ImageId, CameraId>& camera_of,
             const VerificationOptions& verification, int num_threads,
             std::ostream& log, ProgressMode mode) {
  std::map<CameraId, WorkspaceCamera> calibrated;
  for (WorkspaceCamera& c : ReadCalibratedCameras(db)) {
    calibrated.emplace(c.camera.camera_id, std::move(c));
  }
  std::vector<PairId> todo;
  for (const PairSummary& s : db.ReadPairSummaries()) {
    const auto [a, b] = ImageIdsFromPairId(s.pair_id);
    if ((cameras.count(camera_of.at(a)) || cameras.count(camera_of.at(b))) &&
        s.num_matches >= verification.min_inliers) {
      todo.push_back(s.pair_id);
    }
  }
  Progress progress("match", "pairs verified again with the new focal length",
                    todo.size(), log, mode);
  for (size_t begin = 0; begin < todo.size(); begin += kBatch) {
    const size_t count = std::min(kBatch, todo.size() - begin);
    std::vector<PairResult> results(count);
    std::unordered_map<ImageId, std::vector<Keypoint>> keypoints;
    for (size_t i = 0; i < count; ++i) {
      results[i].pair_id = todo[begin + i];
      results[i].matches = db.ReadMatches(todo[begin + i]);
      const auto [a, b] = ImageIdsFromPairId(todo[begin + i]);
      KeypointsOf(db, a, &keypoints);
      KeypointsOf(db, b, &keypoints);
    }
    ParallelFor(count, num_threads, [&](size_t i) {
      const auto [a, b] = ImageIdsFromPairId(results[i].pair_id);
      const WorkspaceCamera& ca = calibrated.at(camera_of.at(a));
      const WorkspaceCamera& cb = calibrated.at(camera_of.at(b));
      VerificationOptions options = verification;
      options.seed = PairSeed(verification.seed, results[i].pair_id);
      const bool known = ca.prior_focal_length && cb.prior_focal_length;
      const bool given = ca.grouping_key == kGivenIntrinsicsKey &&
                         cb.grouping_key == kGivenIntrinsicsKey;
      results[i].geometry = VerifyPair(
          keypoints.at(a), keypoints.at(b), results[i].matches,
          known ? &ca.camera : nullptr, known ? &cb.camera : nullptr, options,
          given ? CalibrationTrust::kGiven : CalibrationTrust::kPrior);
    });
    db.WritePairResults(results);
    progress.Advance(count);
  }
  progress.Finish();
  return static_cast<int>(todo.size());
}

}  // namespace

std::vector<WorkspaceCamera> ReadCalibratedCameras(WorkspaceDatabase& db) {
  std::vector<WorkspaceCamera> cameras = db.ReadCameras();
  const nlohmann::json decisions = ReadDecisions(db);
  for (WorkspaceCamera& c : cameras) {
    const std::string key = std::to_string(c.camera.camera_id);
    if (!decisions.contains(key)) continue;
    const nlohmann::json& d = decisions.at(key);
    if (d.value("replaced", false) && d.value("data_px", 0.0) > 0) {
      SetFocalLength(c.camera.model, c.camera.params.data(),
                     d.at("data_px").get<double>());
      c.prior_focal_length = true;
    }
  }
  return cameras;
}

FocalCheckSummary CheckFocalLengths(WorkspaceDatabase& db,
                                    const VerificationOptions& verification,
                                    int num_threads, std::ostream& log,
                                    ProgressMode mode) {
  const Stopwatch start;
  FocalCheckSummary summary;
  const std::vector<WorkspaceCamera> cameras = db.ReadCameras();
  std::map<ImageId, CameraId> camera_of;
  for (const WorkspaceImage& image : db.ReadImages()) {
    camera_of[image.image_id] = image.camera_id;
  }
  nlohmann::json decisions = ReadDecisions(db);
  // Cameras not checked yet (all of them, or those of images added since).
  std::set<CameraId> to_calibrate;
  for (const WorkspaceCamera& c : cameras) {
    if (c.grouping_key == kGivenIntrinsicsKey) continue;
    if (!decisions.contains(std::to_string(c.camera.camera_id))) {
      to_calibrate.insert(c.camera.camera_id);
    }
  }
  if (!to_calibrate.empty()) {
    const FocalCalibrationInput input =
        BuildInput(db, cameras, camera_of, to_calibrate);
    for (const FocalEstimate& e : CalibrateFocalLengths(input)) {
      decisions[std::to_string(e.camera_id)] = ToJson(e);
    }
    db.WriteMeta(kMetaKey, decisions.dump());
  }
  std::set<CameraId> pending;
  for (const auto& [key, d] : decisions.items()) {
    if (d.value("replaced", false) && !d.value("reverified", false)) {
      pending.insert(static_cast<CameraId>(std::stoul(key)));
    }
  }
  if (!pending.empty()) {
    summary.pairs_reverified =
        Reverify(db, pending, camera_of, verification, num_threads, log, mode);
    for (CameraId id : pending) {
      decisions[std::to_string(id)]["reverified"] = true;
    }
    db.WriteMeta(kMetaKey, decisions.dump());
  }
  for (const auto& [key, d] : decisions.items()) {
    nlohmann::json entry = d;
    entry["camera_id"] = std::stoul(key);
    summary.cameras.push_back(entry);
    char line[320];
    std::snprintf(line, sizeof line,
                  "focal: camera %s: prior %.1f px%s, data %.1f px (%d "
                  "pairs): %s",
                  key.c_str(), d.value("prior_px", 0.0),
                  d.value("prior_from_exif", false) ? " (EXIF)" : " (guess)",
                  d.value("data_px", 0.0), d.value("pairs_used", 0),
                  d.value("decision", std::string()).c_str());
    if (mode != ProgressMode::kQuiet) log << line << "\n";
  }
  summary.seconds = start.Seconds();
  return summary;
}

}  // namespace vantage
