// Which image pairs the matching stage compares: exhaustive, sequential,
// retrieval (each image with its k nearest by global descriptor, a bag of
// words with tf-idf or VLAD, features/retrieval/global_descriptor.h, plus GPS
// and sequence neighbours) or auto (exhaustive for small folders, retrieval
// above). The vocabulary and the global descriptors are kept in the workspace
// and reused on a resumed or slightly grown folder.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "features/retrieval/global_descriptor.h"
#include "features/retrieval/image_retrieval.h"
#include "features/retrieval/metadata_neighbours.h"
#include "features/retrieval/visual_vocabulary.h"
#include "io/workspace/workspace_database.h"
#include "pipeline/base/progress.h"

namespace vantage {

enum class PairSelection { kExhaustive, kSequential, kRetrieval, kAuto };

const char* ToString(PairSelection selection);
// "exhaustive", "sequential", "retrieval", "auto"; nullopt otherwise.
std::optional<PairSelection> PairSelectionFromName(const std::string& name);

struct RetrievalOptions {
  // Nearest images each image is matched with (--retrieval-k); chosen by
  // tools/bench-scale (README): on its 79 images of six scenes, VLAD finds
  // 95.8% of the pairs exhaustive matching verifies with 50 inliers or
  // more at k = 8 and 97.3% at 10; 10 keeps a margin for folders less
  // distinctive than those, for 18% more pairs.
  int k = 10;
  // VLAD by default: on the same folder it found more of those pairs than
  // the bag of words (97.3% against 95.0% at k = 10) from fewer candidates
  // (485 against 577), and its 64 words train in a tenth of the time; as
  // Jegou et al. found, a small VLAD vocabulary matches a far larger bag
  // of words.
  GlobalDescriptorKind descriptor = GlobalDescriptorKind::kVlad;
  // The descriptor's own (DefaultVocabularyOptions): set both together.
  VocabularyOptions vocabulary =
      DefaultVocabularyOptions(GlobalDescriptorKind::kVlad);
  // A stored vocabulary is retrained once the folder holds more than this
  // many times the images it was trained on: a sample of half the folder
  // still represents its appearance, a sample of less may miss whole
  // scenes.
  double retrain_growth = 2;
  // GPS and sequence neighbours added to retrieval (and auto's retrieval).
  bool metadata_neighbours = true;
  int gps_neighbours = 5;    // nearest positions per image
  int sequence_overlap = 3;  // next images of a numbered or timed sequence
  // Query expansion: after the first matching pass, an image verified with
  // another by at least this many inliers is also matched with that
  // image's retrieved neighbours (0: off). 100 inliers is the mapper's
  // strict initial-pair evidence: pairs that solid see the same surfaces.
  int expansion_min_inliers = 0;
  int expansion_max_per_image = 5;  // expansion pairs added per image
  // Connectivity repair: after matching, while the verified view graph is
  // in several parts, each image outside the largest part is matched with
  // up to k more of its retrieved neighbours that lie in other parts, from
  // its ranking down to repair_depth x k (0: off), for up to repair_rounds
  // rounds. Unlike photos of one place (other cameras, zooms, crops,
  // light) rank each other below photos of their own kind, so a folder of
  // them falls apart at any fixed k; spending pairs only where the graph
  // is broken keeps the cost at k pairs per image everywhere else.
  int repair_depth = 5;
  int repair_rounds = 2;
  // A pair that links two images for the mapper: its minimum to connect
  // an image (MapperOptions' pair minimum, 15 inliers).
  int link_min_inliers = 50;
  // Wide matching: each image is also matched with its neighbours ranked
  // k + 1 .. wide_k (0: off), comparing only the strongest wide_features
  // features of each image (the extractor stores them strongest first).
  // One place photographed hundreds of times overlaps far more images than
  // k: on the first 100 of bonsai's walk 3,724 of the 4,950 pairs verify
  // with 50 inliers or more, and the 10 nearest find 16% of them. Matching
  // each pair whole is quadratic in the features (4,500 a bonsai image: 66
  // ms a pair on 2 cores); at wide_k 100 the strongest 1,536 cost 9-11 ms
  // and verify 96% of those pairs (1,024: 89%, 2,048: 98% at twice the
  // cost). The nearest k keep all their features: they are the pairs each
  // image leans on. Off by default: on all of bonsai the extra pairs made
  // the model worse (README "Pair selection"). 0 features: every feature.
  int wide_k = 0;
  int wide_features = 1536;

  std::string Check() const;  // empty if valid
};

// `auto` uses exhaustive matching while n - 1 <= 2 k: retrieval selects up
// to n k pairs (each image's k, less the pairs found from both ends), so
// below that size it cannot save more than half of exhaustive's
// n (n - 1) / 2 pairs and would risk missing some.
bool AutoChoosesExhaustive(int num_images, int retrieval_k);

struct CandidatePairs {
  PairSelection used = PairSelection::kExhaustive;  // auto resolved
  IndexPairs pairs;  // (i, j) indices into the name-sorted images, sorted
  // Retrieval's neighbours of each image (empty unless retrieval ran): the
  // k nearest, and the ranking down to repair_depth x k for the repair.
  std::vector<std::vector<RetrievedImage>> neighbours;
  std::vector<std::vector<RetrievedImage>> ranked;
  // Wide matching's pairs (RetrievalOptions::wide_k): each image with its
  // neighbours ranked k + 1 .. wide_k, less those in `pairs`; sorted.
  IndexPairs wide;
  nlohmann::json report;  // what was selected and why (report.json)
};

// `by_name`: the workspace's images sorted by name. Trains or reuses the
// vocabulary and computes missing global descriptors when retrieval runs.
CandidatePairs SelectCandidatePairs(WorkspaceDatabase& db,
                                    const std::vector<WorkspaceImage>& by_name,
                                    PairSelection selection, int overlap,
                                    const RetrievalOptions& retrieval,
                                    int num_threads, Progress& log);

// Query expansion (RetrievalOptions::expansion_min_inliers): pairs (a, c)
// not in `selected` where c is a retrieved neighbour of an image b that a
// is verified with by enough inliers; per image, the candidates named by
// the most such b first, then the most similar. `inliers` holds the
// verified pairs' inlier counts as (i, j, count), i < j.
IndexPairs QueryExpansionPairs(
    const std::vector<std::vector<RetrievedImage>>& neighbours,
    const std::vector<std::tuple<int, int, int>>& inliers,
    const IndexPairs& selected, const RetrievalOptions& options);

// Connectivity repair (RetrievalOptions::repair_depth): the parts of the
// view graph of `num_images` images whose pairs have at least
// link_min_inliers (`inliers` as above), and for each image outside the
// largest part up to k pairs (i, j), i < j, not in `selected`, with the
// images of other parts it ranks highest. `unplaced` (indices, may be
// empty): images a mapper left out of its largest model, repaired as if
// outside the largest part, with the images not unplaced. `parts`
// (optional) receives the number of parts.
IndexPairs ConnectivityRepairPairs(
    int num_images, const std::vector<std::vector<RetrievedImage>>& ranked,
    const std::vector<std::tuple<int, int, int>>& inliers,
    const IndexPairs& selected, const RetrievalOptions& options,
    const std::set<int>& unplaced = {}, int* parts = nullptr);

}  // namespace vantage
