#include "pipeline/stages/matching_stage.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <set>
#include <tuple>
#include <unordered_map>

#include "features/retrieval/pair_selection.h"
#include "io/files/atomic_write.h"
#include "io/workspace/workspace_report.h"
#include "pipeline/base/error.h"
#include "pipeline/base/parallel_for.h"
#include "pipeline/base/process_memory.h"
#include "pipeline/base/stopwatch.h"
#include "pipeline/stages/camera_prior.h"
#include "pipeline/stages/colmap_database_transfer.h"
#include "pipeline/stages/focal_check_stage.h"
#include "pipeline/stages/image_diagnosis.h"
#include "pipeline/stages/option_text.h"
#include "pipeline/stages/track_closure_pairs.h"

namespace vantage {
namespace {

// What one pair needs of an image.
struct ImageData {
  std::vector<Keypoint> keypoints;
  std::unique_ptr<PreparedDescriptors> descriptors;
  const Camera* camera = nullptr;  // null: focal unknown, verify with F
  CalibrationTrust trust = CalibrationTrust::kPrior;
};

// The images of the current batch of pairs, loaded from the workspace and
// prepared for matching once however many pairs of the batch use them;
// images no pair of the batch needs are dropped, so memory stays bounded
// by the batch size, not the number of images.
class ImageCache {
 public:
  // max_features > 0: only each image's first (strongest) max_features
  // descriptors are matched; match indices still index the keypoints.
  // Without descriptors: keypoints and cameras only, for pairs whose
  // correspondences are given (track closure).
  ImageCache(WorkspaceDatabase* db, const MatchOptions& match,
             int max_features = 0, bool descriptors = true)
      : db_(db),
        match_(match),
        max_features_(max_features),
        descriptors_(descriptors) {
    for (WorkspaceCamera& c : ReadCalibratedCameras(*db_)) {
      const CameraId id = c.camera.camera_id;
      cameras_.emplace(id, std::move(c));
    }
  }

  void LoadFor(const PairId* pairs, size_t count, int num_threads) {
    std::set<ImageId> needed;
    for (size_t k = 0; k < count; ++k) {
      const auto [a, b] = ImageIdsFromPairId(pairs[k]);
      needed.insert(a);
      needed.insert(b);
    }
    for (auto it = images_.begin(); it != images_.end();) {
      it = needed.count(it->first) ? std::next(it) : images_.erase(it);
    }
    std::vector<std::pair<ImageId, Descriptors>> to_prepare;
    for (ImageId id : needed) {
      if (images_.count(id)) continue;
      ImageData& data = images_[id];
      data.keypoints = db_->ReadKeypoints(id);
      data.camera = CameraOf(id);
      data.trust = TrustOf(id);
      if (!descriptors_) continue;
      to_prepare.emplace_back(id, db_->ReadDescriptors(id));
      Descriptors& d = to_prepare.back().second;
      if (max_features_ > 0 && d.rows() > max_features_) {
        d.conservativeResize(max_features_, Eigen::NoChange);
      }
    }
    ParallelFor(to_prepare.size(), num_threads, [&](size_t i) {
      // Distinct entries, all inserted above: safe to fill concurrently.
      images_.at(to_prepare[i].first).descriptors =
          PrepareDescriptors(to_prepare[i].second, match_);
    });
  }

  const ImageData& at(ImageId id) const { return images_.at(id); }

 private:
  const Camera* CameraOf(ImageId id) {
    if (camera_of_.empty()) {
      for (const WorkspaceImage& image : db_->ReadImages()) {
        const WorkspaceCamera& c = cameras_.at(image.camera_id);
        camera_of_[image.image_id] = c.prior_focal_length ? &c.camera : nullptr;
        trust_of_[image.image_id] = c.grouping_key == kGivenIntrinsicsKey
                                        ? CalibrationTrust::kGiven
                                        : CalibrationTrust::kPrior;
      }
    }
    return camera_of_.at(id);
  }
  CalibrationTrust TrustOf(ImageId id) const { return trust_of_.at(id); }

  WorkspaceDatabase* db_;
  const MatchOptions& match_;
  const int max_features_;
  const bool descriptors_;
  std::unordered_map<CameraId, WorkspaceCamera> cameras_;
  std::unordered_map<ImageId, const Camera*> camera_of_;
  std::unordered_map<ImageId, CalibrationTrust> trust_of_;
  std::unordered_map<ImageId, ImageData> images_;
};

// Correspondences given instead of matched (track closure's), by pair id.
using GivenMatches = std::unordered_map<PairId, std::vector<FeatureMatch>>;

PairResult MatchPair(PairId pair_id, const ImageCache& cache,
                     const MatchOptions& match,
                     VerificationOptions verification,
                     const GivenMatches* given) {
  PairResult r;
  r.pair_id = pair_id;
  const auto [a, b] = ImageIdsFromPairId(pair_id);
  const ImageData& image1 = cache.at(a);
  const ImageData& image2 = cache.at(b);
  r.matches = given != nullptr ? given->at(pair_id)
                               : MatchDescriptors(*image1.descriptors,
                                                  *image2.descriptors, match);
  verification.seed = PairSeed(verification.seed, pair_id);
  // A pair is judged as given only when both calibrations are the user's.
  const CalibrationTrust trust =
      image1.trust == CalibrationTrust::kGiven &&
              image2.trust == CalibrationTrust::kGiven
          ? CalibrationTrust::kGiven
          : CalibrationTrust::kPrior;
  r.geometry = VerifyPair(image1.keypoints, image2.keypoints, r.matches,
                          image1.camera, image2.camera, verification, trust);
  // Failed ones too, so that a later selection still matches them whole.
  if (given != nullptr) r.geometry.risks |= kRiskChained;
  return r;
}

const char* RobustMethodName(RobustMethod method) {
  return method == RobustMethod::kMagsac ? "magsac" : "accurate";
}

// The pairs as pair ids, in the order given.
std::vector<PairId> ToPairIds(const IndexPairs& indices,
                              const std::vector<WorkspaceImage>& by_name) {
  std::vector<PairId> pairs;
  pairs.reserve(indices.size());
  for (const auto& [i, j] : indices) {
    pairs.push_back(
        PairIdFromImageIds(by_name[i].image_id, by_name[j].image_id));
  }
  return pairs;
}

// The verified pairs among `selected` as (i, j, inliers) in name indices.
std::vector<std::tuple<int, int, int>> VerifiedInliers(
    const std::vector<PairSummary>& stored, const IndexPairs& selected,
    const std::vector<WorkspaceImage>& by_name) {
  std::unordered_map<PairId, const PairSummary*> by_id;
  for (const PairSummary& pair : stored) by_id[pair.pair_id] = &pair;
  std::vector<std::tuple<int, int, int>> verified;
  for (const auto& [i, j] : selected) {
    const auto it = by_id.find(
        PairIdFromImageIds(by_name[i].image_id, by_name[j].image_id));
    if (it != by_id.end() && IsVerified(it->second->type)) {
      verified.emplace_back(i, j, it->second->num_inliers);
    }
  }
  return verified;
}

void WritePairList(const std::string& path, const IndexPairs& pairs,
                   const std::vector<WorkspaceImage>& by_name) {
  std::string text;
  for (const auto& [i, j] : pairs) {
    text += by_name[i].name + " " + by_name[j].name + "\n";
  }
  WriteFileAtomically(path, text);
}

// Types, matches and inliers over the selected pairs, whichever run tried
// them.
void CountSelectedPairs(const std::vector<PairSummary>& stored,
                        const std::vector<PairId>& selected,
                        MatchingStageSummary* summary) {
  const std::set<PairId> selected_set(selected.begin(), selected.end());
  for (const PairSummary& pair : stored) {
    if (selected_set.count(pair.pair_id) == 0) continue;
    ++summary->pairs_by_type[ToString(pair.type)];
    summary->total_matches += pair.num_matches;
    if (IsVerified(pair.type)) {
      ++summary->pairs_verified;
      summary->total_inliers += pair.num_inliers;
      for (uint32_t bit = 1; bit <= kRiskChained; bit <<= 1) {
        if (pair.risks & bit) ++summary->pairs_flagged_by_risk[RiskNames(bit)];
      }
    } else if (pair.type == TwoViewGeometryType::kDegenerate) {
      ++summary->pairs_rejected_by_reason[ToString(pair.rejection)];
    }
  }
}

// Matches (or takes from `given`) and verifies `todo` in batches (one
// transaction each); adds half of each pair's time to each of its images
// in `image_seconds`.
void MatchPairs(const std::vector<PairId>& todo,
                const MatchingStageOptions& options, const MatchOptions& match,
                ImageCache* cache, WorkspaceDatabase* db,
                std::unordered_map<ImageId, double>* image_seconds,
                std::ostream& log, const GivenMatches* given = nullptr) {
  Progress progress("match", "pairs", todo.size(), log, options.progress);
  for (size_t begin = 0; begin < todo.size(); begin += options.batch_size) {
    const size_t count =
        std::min<size_t>(options.batch_size, todo.size() - begin);
    cache->LoadFor(&todo[begin], count, options.num_threads);
    std::vector<PairResult> results(count);
    std::vector<double> pair_seconds(count);
    ParallelFor(count, options.num_threads, [&](size_t i) {
      const Stopwatch start;
      results[i] = MatchPair(todo[begin + i], *cache, match,
                             options.verification, given);
      pair_seconds[i] = start.Seconds();
      progress.Advance();
    });
    db->WritePairResults(results);  // in pair order, whatever finished first
    for (size_t i = 0; i < count; ++i) {
      const auto [a, b] = ImageIdsFromPairId(todo[begin + i]);
      (*image_seconds)[a] += pair_seconds[i] / 2;
      (*image_seconds)[b] += pair_seconds[i] / 2;
    }
  }
  progress.Finish();
}

// Track closure (track_closure_pairs.h): the pairs the stored verified
// pairs chain, not tried yet, verified from their shared tracks. Returns
// the pairs verified this way.
std::vector<PairId> VerifyClosurePairs(
    const MatchingStageOptions& options,
    const std::vector<WorkspaceImage>& images, WorkspaceDatabase* db,
    std::unordered_map<ImageId, double>* image_seconds, std::ostream& log,
    Progress* selection_log) {
  std::vector<VerifiedInlierMatches> verified;
  for (const PairSummary& pair : db->ReadPairSummaries()) {
    // Chained pairs are left unread: their correspondences lie inside the
    // tracks the matched pairs make, so they would join nothing (on a
    // finished bonsai workspace, 13.6k of the 15.4k pairs to read).
    if (!IsVerified(pair.type) || (pair.risks & kRiskChained)) continue;
    std::optional<TwoViewGeometry> geometry =
        db->ReadTwoViewGeometry(pair.pair_id);
    if (geometry) {
      verified.push_back({pair.pair_id, std::move(geometry->inlier_matches)});
    }
  }
  std::vector<std::pair<ImageId, int>> num_keypoints;
  for (const WorkspaceImage& image : images) {
    num_keypoints.emplace_back(image.image_id, image.num_keypoints);
  }
  std::vector<ClosurePair> closure = TrackClosurePairs(
      verified, num_keypoints, db->ReadTriedPairIds(), options.closure);
  GivenMatches given;
  std::vector<PairId> ids;
  for (ClosurePair& pair : closure) {
    ids.push_back(pair.pair_id);
    given.emplace(pair.pair_id, std::move(pair.matches));
  }
  selection_log->Info(
      "match: track closure: " + std::to_string(ids.size()) +
      " more pairs whose features the verified pairs chain into at least " +
      std::to_string(options.closure.min_shared_tracks) +
      " common tracks, verified from those tracks");
  ImageCache cache(db, options.match, 0, /*descriptors=*/false);
  MatchPairs(ids, options, options.match, &cache, db, image_seconds, log,
             &given);
  return ids;
}

// Names a stored selection: its pairs in order and the matching options
// (FNV-1a, 64 bits, as hex), so a shard cut from another selection, or
// made with other options, is told apart by `vantage merge`.
std::string SelectionId(const std::vector<PairId>& pairs,
                        const OptionsFingerprint& options) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) {
      h = (h ^ bytes[i]) * 1099511628211ull;
    }
  };
  for (PairId id : pairs) mix(&id, sizeof id);
  const std::string text = nlohmann::json(options).dump();
  mix(text.data(), text.size());
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// `vantage match --shard I/N`: the shard's block of the stored selection,
// features read from a snapshot of the workspace, results into the shard's
// own workspace. Resumes like the stage: pairs the shard holds are skipped.
MatchingStageSummary RunMatchingShard(const MatchingStageOptions& options,
                                      std::ostream& log) {
  const ShardSpec& spec = *options.shard;
  WorkspaceDatabase source(options.workspace,
                           WorkspaceDatabase::OpenMode::kSnapshot);
  std::string selection_id;
  const std::vector<PairId> selected = source.ReadSelectedPairs(&selection_id);
  if (selection_id.empty()) {
    throw InputError(options.workspace +
                     ": no stored pair selection; run `vantage match -w " +
                     options.workspace + " --select-only` first");
  }
  const std::optional<std::string> stored_options =
      source.ReadMeta("matching_options");
  if (!stored_options || nlohmann::json::parse(*stored_options) !=
                             nlohmann::json(options.Fingerprint())) {
    throw InputError(options.workspace +
                     ": the stored selection was made with other matching "
                     "options; give the shards the options of `--select-only`");
  }
  const auto [begin, end] = ShardBlock(selected.size(), spec);
  WorkspaceDatabase shard(ShardFolder(options.workspace, "match", spec),
                          WorkspaceDatabase::OpenMode::kCreate);
  // A shard folder left from another selection holds other pairs.
  if (shard.ReadMeta("shard_source").value_or(selection_id) != selection_id) {
    shard.ClearMatches();
  }
  shard.ResetMatchesIfOptionsChanged(options.Fingerprint());
  BeginShard(shard, "match", spec, selection_id);
  const std::set<PairId> tried = shard.ReadTriedPairIds();
  std::vector<PairId> todo;
  for (size_t i = begin; i < end; ++i) {
    if (tried.count(selected[i]) == 0) todo.push_back(selected[i]);
  }
  MatchingStageSummary summary;
  summary.pairs_selected = static_cast<int>(end - begin);
  summary.pairs_skipped = static_cast<int>(end - begin - todo.size());
  summary.pairs_tried = static_cast<int>(todo.size());
  Progress lines("match", "pairs", 0, log, options.progress);
  lines.Info("match: shard " + std::to_string(spec.index) + "/" +
             std::to_string(spec.count) + ": pairs " + std::to_string(begin) +
             ".." + std::to_string(end) + " of " +
             std::to_string(selected.size()) + " selected, skipped " +
             std::to_string(summary.pairs_skipped) + " already matched, " +
             std::to_string(todo.size()) + " to match");
  MatchOptions match = options.match;
  match.num_threads = 1;  // the parallelism is across pairs
  ImageCache cache(&source, match);
  std::unordered_map<ImageId, double> image_seconds;
  MatchPairs(todo, options, match, &cache, &shard, &image_seconds, log);
  FinishShard(shard);
  summary.seconds = lines.ElapsedSeconds();
  summary.peak_memory_mb = PeakMemoryBytes() / 1048576.0;
  UpdateWorkspaceReport(
      shard.folder(), "match",
      {{"shard", {{"index", spec.index}, {"count", spec.count}}},
       {"pairs", summary.pairs_selected},
       {"pairs_matched", summary.pairs_tried},
       {"seconds", summary.seconds},
       {"peak_memory_mb", summary.peak_memory_mb}});
  return summary;
}

// A workspace imported from a COLMAP database keeps COLMAP's verified
// matches as they are: no pairs of ours, no re-verification by the focal
// check (which would replace COLMAP's geometry with ours).
MatchingStageSummary KeepImportedMatches(WorkspaceDatabase& db,
                                         const std::string& source,
                                         std::ostream& log, ProgressMode mode) {
  MatchingStageSummary summary;
  summary.num_images = static_cast<int>(db.ReadImages().size());
  std::vector<PairId> all;
  const std::vector<PairSummary> stored = db.ReadPairSummaries();
  for (const PairSummary& pair : stored) all.push_back(pair.pair_id);
  summary.pairs_selected = static_cast<int>(all.size());
  summary.pairs_skipped = summary.pairs_selected;
  CountSelectedPairs(stored, all, &summary);
  Progress progress("match", "pairs", 0, log, mode);
  progress.Info("match: the workspace's " + std::to_string(all.size()) +
                " pairs (" + std::to_string(summary.pairs_verified) +
                " verified) were imported (" + source + "); not matching");
  summary.seconds = progress.ElapsedSeconds();
  return summary;
}

}  // namespace

uint64_t PairSeed(uint64_t seed, PairId pair_id) {
  uint64_t z = seed ^ (pair_id + 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::string MatchingStageOptions::Check() const {
  if (workspace.empty()) return "-w WORKSPACE is required";
  if (selection == PairSelection::kSequential && overlap < 1) {
    return "--overlap must be >= 1";
  }
  if (const std::string why = retrieval.Check(); !why.empty()) return why;
  if (const std::string why = closure.Check(); !why.empty()) return why;
  if (num_threads < 1) return "--threads must be >= 1";
  if (batch_size < 1) return "batch size must be >= 1";
  if (const std::string why = match.Check(); !why.empty()) return why;
  return verification.Check();
}

OptionsFingerprint MatchingStageOptions::Fingerprint() const {
  const VerificationOptions& v = verification;
  return {
      {"ratio", OptionText(match.ratio)},
      {"mutual", match.mutual ? "true" : "false"},
      {"backend",
       match.backend == MatcherBackend::kFlann ? "flann" : "brute-force"},
      {"flann_trees", std::to_string(match.flann_trees)},
      {"flann_checks", std::to_string(match.flann_checks)},
      {"min_inliers", std::to_string(v.min_inliers)},
      {"max_error_px", OptionText(v.max_error_px)},
      {"confidence", OptionText(v.confidence)},
      {"max_iterations", std::to_string(v.max_iterations)},
      {"planar_inlier_ratio", OptionText(v.planar_inlier_ratio)},
      {"min_parallax_px", OptionText(v.min_parallax_px)},
      {"max_rotation_std_px", OptionText(v.max_rotation_std_px)},
      {"max_viewing_angle_deg", OptionText(v.max_viewing_angle_deg)},
      {"min_e_f_inlier_ratio", OptionText(v.min_e_f_inlier_ratio)},
      {"max_false_alarms", OptionText(v.max_false_alarms)},
      {"seed", std::to_string(v.seed)},
      {"method", RobustMethodName(v.method)},
      // Not the wide matching's features: like k, they choose which pairs
      // are matched how, and a pair already tried keeps its result.
  };
}

nlohmann::json MatchingStageSummary::ToJson() const {
  return {{"images", num_images},
          {"selection", ToString(selection_used)},
          {"pair_selection", selection},
          {"pairs_selected", pairs_selected},
          {"pairs_from_query_expansion", pairs_from_query_expansion},
          {"pairs_from_connectivity_repair", pairs_from_repair},
          {"pairs_from_wide_matching", pairs_from_wide},
          {"pairs_from_track_closure", pairs_from_closure},
          {"pairs_skipped", pairs_skipped},
          {"pairs_tried", pairs_tried},
          {"pairs_verified", pairs_verified},
          {"total_matches", total_matches},
          {"total_inliers", total_inliers},
          {"pairs_by_type", pairs_by_type},
          {"pairs_rejected_by_reason", pairs_rejected_by_reason},
          {"pairs_flagged_by_risk", pairs_flagged_by_risk},
          {"focal_calibration", focal_calibration},
          {"pairs_reverified", pairs_reverified},
          {"options_changed", options_changed},
          {"seconds", seconds},
          {"seconds_by_step",
           {{"selection", selection_seconds},
            {"pair_matching", pair_matching_seconds},
            {"focal_check", focal_check_seconds},
            {"wide_matching", wide_matching_seconds},
            {"track_closure", closure_seconds}}},
          {"seconds_per_image", num_images > 0 ? seconds / num_images : 0.0},
          {"image_seconds", image_seconds},
          {"peak_memory_mb", peak_memory_mb}};
}

MatchingStageSummary RunMatchingStage(const MatchingStageOptions& options,
                                      std::ostream& log) {
  if (const std::string why = options.Check(); !why.empty()) {
    throw InputError("match: " + why);
  }
  if (options.shard) return RunMatchingShard(options, log);
  WorkspaceDatabase db(options.workspace,
                       WorkspaceDatabase::OpenMode::kExisting);
  if (std::optional<std::string> source = db.ReadMeta(kImportedFromKey)) {
    return KeepImportedMatches(db, *source, log, options.progress);
  }
  MatchingStageSummary summary;

  std::vector<WorkspaceImage> by_name = db.ReadImages();
  std::sort(by_name.begin(), by_name.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  summary.num_images = static_cast<int>(by_name.size());
  // Lines of the selection and the stage's clock (no bar: total 0).
  Progress selection_log("match", "pairs", 0, log, options.progress);
  CandidatePairs candidates = SelectCandidatePairs(
      db, by_name, options.selection, options.overlap, options.retrieval,
      options.num_threads, selection_log);
  summary.selection_seconds = selection_log.ElapsedSeconds();
  summary.selection_used = candidates.used;
  summary.selection = candidates.report;
  if (!options.list_pairs_path.empty()) {
    IndexPairs listed = candidates.pairs;
    listed.insert(listed.end(), candidates.wide.begin(), candidates.wide.end());
    WritePairList(options.list_pairs_path, listed, by_name);
    summary.pairs_selected = static_cast<int>(listed.size());
    return summary;
  }
  summary.options_changed =
      db.ResetMatchesIfOptionsChanged(options.Fingerprint());
  std::vector<PairId> selected = ToPairIds(candidates.pairs, by_name);
  // Chained pairs (track closure) count as not tried: a selection that
  // asks for one matches it whole, since only matching finds
  // correspondences the tracks do not hold (what a connectivity repair
  // needs across the parts of a folder).
  const std::set<PairId> tried = db.ReadMatchedPairIds();
  std::vector<PairId> todo;
  for (PairId id : selected) {
    if (tried.count(id) == 0) todo.push_back(id);
  }
  summary.pairs_selected = static_cast<int>(selected.size());
  summary.pairs_skipped = static_cast<int>(selected.size() - todo.size());
  if (options.select_only) {
    db.WriteSelectedPairs(todo, SelectionId(todo, options.Fingerprint()));
    selection_log.Info("match: " + std::to_string(selected.size()) +
                       " pairs selected (" + ToString(candidates.used) + "), " +
                       std::to_string(todo.size()) +
                       " not yet matched stored for `vantage match --shard`");
    return summary;
  }

  if (!summary.options_changed.empty()) {
    selection_log.Note("match: matching options changed (" +
                       summary.options_changed +
                       "): cleared the stored matches of every pair");
  }
  if (options.retrieval.wide_k > 0 &&
      candidates.used != PairSelection::kRetrieval) {
    // Wide matching ranks neighbours by retrieval; other selections have
    // no ranking (exhaustive already holds every pair).
    selection_log.Note("match: --wide-k has no effect: the pairs are " +
                       std::string(ToString(candidates.used)) +
                       ", not retrieval");
  }
  selection_log.Info("match: " + std::to_string(by_name.size()) + " images, " +
                     std::to_string(selected.size()) + " pairs selected (" +
                     ToString(candidates.used) + "), skipped " +
                     std::to_string(summary.pairs_skipped) +
                     " already matched, " + std::to_string(todo.size()) +
                     " to match");

  MatchOptions match = options.match;
  match.num_threads = 1;  // the parallelism is across pairs
  ImageCache cache(&db, match);
  const Stopwatch matching_start;
  std::unordered_map<ImageId, double> image_seconds;
  MatchPairs(todo, options, match, &cache, &db, &image_seconds, log);
  summary.pairs_tried += static_cast<int>(todo.size());
  IndexPairs selected_pairs = candidates.pairs;  // as indices, growing
  // A later pass's pairs: selected, matched (from `pass_cache`) where not
  // tried yet, counted.
  auto match_more = [&](const IndexPairs& more, const std::string& what,
                        ImageCache* pass_cache) {
    std::vector<PairId> to_match;
    for (PairId id : ToPairIds(more, by_name)) {
      selected.push_back(id);
      if (tried.count(id) == 0) to_match.push_back(id);
    }
    selected_pairs.insert(selected_pairs.end(), more.begin(), more.end());
    selection_log.Info("match: " + what + ": " + std::to_string(more.size()) +
                       " more pairs, " + std::to_string(to_match.size()) +
                       " to match");
    MatchPairs(to_match, options, match, pass_cache, &db, &image_seconds, log);
    summary.pairs_tried += static_cast<int>(to_match.size());
    summary.pairs_skipped += static_cast<int>(more.size() - to_match.size());
    summary.pairs_selected += static_cast<int>(more.size());
  };
  if (!candidates.neighbours.empty()) {
    // Query expansion: a second pass over the neighbours of solidly
    // verified images.
    const IndexPairs more = QueryExpansionPairs(
        candidates.neighbours,
        VerifiedInliers(db.ReadPairSummaries(), candidates.pairs, by_name),
        candidates.pairs, options.retrieval);
    if (!more.empty()) {
      match_more(more, "query expansion", &cache);
      summary.pairs_from_query_expansion = static_cast<int>(more.size());
    }
  }
  // Connectivity repair: more pairs only for the images outside the
  // verified view graph's largest part (RetrievalOptions::repair_depth).
  std::set<int> unplaced;
  for (size_t i = 0; i < by_name.size(); ++i) {
    if (options.unplaced_images.count(by_name[i].name)) {
      unplaced.insert(static_cast<int>(i));
    }
  }
  for (int round = 0;
       round < options.retrieval.repair_rounds && !candidates.ranked.empty();
       ++round) {
    int parts = 1;
    const IndexPairs more = ConnectivityRepairPairs(
        static_cast<int>(by_name.size()), candidates.ranked,
        VerifiedInliers(db.ReadPairSummaries(), selected_pairs, by_name),
        selected_pairs, options.retrieval, unplaced, &parts);
    if (more.empty()) break;
    match_more(more,
               "connectivity repair: the verified view graph is in " +
                   std::to_string(parts) + " parts" +
                   (unplaced.empty()
                        ? std::string()
                        : ", " + std::to_string(unplaced.size()) +
                              " images outside the mapper's largest model"),
               &cache);
    summary.pairs_from_repair += static_cast<int>(more.size());
  }
  summary.pair_matching_seconds = matching_start.Seconds();
  const Stopwatch focal_start;
  const FocalCheckSummary focal = CheckFocalLengths(
      db, options.verification, options.num_threads, log, options.progress);
  summary.focal_check_seconds = focal_start.Seconds();
  // Wide matching (RetrievalOptions::wide_k) after the focal check, so that
  // its pairs are verified with the checked focal lengths once, not again.
  if (!candidates.wide.empty()) {
    const Stopwatch wide_start;
    ImageCache wide_cache(&db, match, options.retrieval.wide_features);
    match_more(candidates.wide,
               "wide matching: neighbours ranked " +
                   std::to_string(options.retrieval.k + 1) + " to " +
                   std::to_string(options.retrieval.wide_k) + ", " +
                   (options.retrieval.wide_features > 0
                        ? "the strongest " +
                              std::to_string(options.retrieval.wide_features) +
                              " features"
                        : std::string("every feature")),
               &wide_cache);
    summary.pairs_from_wide = static_cast<int>(candidates.wide.size());
    summary.wide_matching_seconds = wide_start.Seconds();
  }
  if (options.closure.min_shared_tracks > 0) {
    const Stopwatch closure_start;
    const std::vector<PairId> closure = VerifyClosurePairs(
        options, by_name, &db, &image_seconds, log, &selection_log);
    selected.insert(selected.end(), closure.begin(), closure.end());
    summary.pairs_from_closure = static_cast<int>(closure.size());
    summary.pairs_tried += static_cast<int>(closure.size());
    summary.pairs_selected += static_cast<int>(closure.size());
    summary.closure_seconds = closure_start.Seconds();
  }
  for (const WorkspaceImage& image : by_name) {
    const auto it = image_seconds.find(image.image_id);
    summary.image_seconds[image.name] =
        it == image_seconds.end() ? 0.0 : it->second;
  }
  summary.focal_calibration = focal.cameras;
  summary.pairs_reverified = focal.pairs_reverified;

  CountSelectedPairs(db.ReadPairSummaries(), selected, &summary);
  summary.degenerate_images = DiagnoseDegenerateImages(db, selected);
  for (const WorkspaceImage& image : by_name) {
    const auto it = summary.degenerate_images.find(image.image_id);
    if (it != summary.degenerate_images.end()) {
      selection_log.Note("match: " + image.name + ": " + it->second);
    }
  }
  summary.seconds = selection_log.ElapsedSeconds();
  summary.peak_memory_mb = PeakMemoryBytes() / 1048576.0;
  nlohmann::json report = summary.ToJson();
  report["selection_requested"] = ToString(options.selection);
  if (summary.selection_used == PairSelection::kSequential) {
    report["overlap"] = options.overlap;
  }
  report["threads"] = options.num_threads;
  report["options"] = options.Fingerprint();
  UpdateWorkspaceReport(options.workspace, "match", report);
  return summary;
}

}  // namespace vantage
