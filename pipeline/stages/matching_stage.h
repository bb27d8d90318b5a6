// `vantage match`: selects image pairs, matches and verifies the ones not
// yet tried on N threads (one pair per task), and writes the results in
// pair order, a batch per transaction, so that a killed run resumes where
// it stopped. Verification is seeded from the pair id: the stored results
// are the same for any thread count and any interruption.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <set>
#include <string>

#include "features/geometry/two_view_verification.h"
#include "features/matching/matcher.h"
#include "io/workspace/workspace_database.h"
#include "pipeline/base/progress.h"
#include "pipeline/stages/pair_candidates.h"
#include "pipeline/stages/shard_spec.h"
#include "pipeline/stages/track_closure_pairs.h"

namespace vantage {

struct MatchingStageOptions {
  std::string workspace;  // folder made by `vantage features`
  // auto: exhaustive for small folders, retrieval above (pair_candidates.h)
  PairSelection selection = PairSelection::kAuto;
  int overlap = 10;            // sequential: each image with the next `overlap`
  RetrievalOptions retrieval;  // retrieval and auto
  // When set, the selected pairs are written there (one "name1 name2" line
  // each) and nothing is matched: to inspect or benchmark a selection.
  std::string list_pairs_path;
  // Store the selected pairs not yet matched in the workspace (its
  // selected_pairs table) for `vantage match --shard` jobs, and match
  // nothing.
  bool select_only = false;
  // Set: match only this shard's block of the stored selection, reading
  // the workspace as a read-only snapshot and writing the results to
  // WORKSPACE/shards/match-I-of-N (shard_spec.h), for `vantage merge`. The
  // selection options are not used: the stored selection is.
  std::optional<ShardSpec> shard;
  // Images a mapper run left outside its largest model (names): the
  // connectivity repair (RetrievalOptions::repair_depth) treats them as
  // outside the largest part even where the view graph links them, and
  // pairs them first with images inside the model.
  std::set<std::string> unplaced_images;
  // After matching: the pairs the verified ones chain by shared tracks,
  // verified from those tracks (track_closure_pairs.h). Like the wide
  // matching's options, not part of the fingerprint: they choose pairs,
  // and a pair already tried keeps its result.
  TrackClosureOptions closure;
  MatchOptions match;
  // Its `seed` is mixed with each pair id to seed that pair's RANSAC.
  VerificationOptions verification;
  int num_threads = 2;  // pairs matched at once
  // Pairs per transaction: a killed run loses at most this many. Small
  // enough to lose little, large enough that commits cost nothing.
  int batch_size = 32;
  ProgressMode progress = ProgressMode::kAuto;

  std::string Check() const;  // empty if valid, else what is wrong
  // The options that change a pair's stored result (not the selection or
  // the threads): when they differ from the workspace's, its matches are
  // cleared and every pair is redone.
  OptionsFingerprint Fingerprint() const;
};

struct MatchingStageSummary {
  int num_images = 0;
  PairSelection selection_used = PairSelection::kExhaustive;  // auto resolved
  nlohmann::json selection;  // how the pairs were selected (retrieval)
  int pairs_selected = 0;
  int pairs_from_query_expansion = 0;  // of pairs_selected
  int pairs_from_repair = 0;           // of pairs_selected
  int pairs_from_wide = 0;             // of pairs_selected (wide_k)
  int pairs_from_closure = 0;          // of pairs_selected (track closure)
  int pairs_skipped = 0;               // tried by an earlier run
  int pairs_tried = 0;                 // by this run
  // Over every selected pair, including those of earlier runs:
  int pairs_verified = 0;  // calibrated, uncalibrated, planar or panoramic
  int64_t total_matches = 0;
  int64_t total_inliers = 0;  // inlier correspondences of verified pairs
  std::map<std::string, int> pairs_by_type;  // ToString(type) -> count
  // Degenerate pairs by why (ToString(PairRejection)), and verified pairs
  // kept with a risk flag by flag (RiskNames of one bit).
  std::map<std::string, int> pairs_rejected_by_reason;
  std::map<std::string, int> pairs_flagged_by_risk;
  // The focal lengths checked against the pairs (focal_check_stage.h), per
  // camera, and how many pairs were verified again with a replaced one.
  nlohmann::json focal_calibration = nlohmann::json::array();
  int pairs_reverified = 0;
  std::string options_changed;  // what was cleared, empty if nothing
  // Images whose pairs cannot place them (copies, panoramas), with why
  // (pipeline/stages/image_diagnosis.h).
  std::map<ImageId, std::string> degenerate_images;
  double seconds = 0;
  // Where the time went: choosing the pairs (vocabulary, global
  // descriptors, retrieval), matching and verifying them (both passes),
  // checking the focal lengths.
  double selection_seconds = 0;
  double pair_matching_seconds = 0;
  double focal_check_seconds = 0;
  double wide_matching_seconds = 0;  // of seconds (wide_k)
  double closure_seconds = 0;        // of seconds (track closure)
  // Per image (by name): half the time of every pair it was matched in by
  // this run, summed over threads; what an image costs matching.
  std::map<std::string, double> image_seconds;
  double peak_memory_mb = 0;

  nlohmann::json ToJson() const;
};

// Throws InputError for a missing or foreign workspace or invalid options.
// Progress and notes go to `log`.
MatchingStageSummary RunMatchingStage(const MatchingStageOptions& options,
                                      std::ostream& log);

// The RANSAC seed of a pair: `seed` and the pair id mixed (splitmix64).
uint64_t PairSeed(uint64_t seed, PairId pair_id);

}  // namespace vantage
