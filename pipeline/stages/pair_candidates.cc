#include "pipeline/stages/pair_candidates.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <tuple>

#include "features/retrieval/global_descriptor.h"
#include "features/retrieval/pair_selection.h"
#include "pipeline/base/error.h"
#include "pipeline/base/parallel_for.h"
#include "pipeline/base/stopwatch.h"

namespace vantage {
namespace {

// What a stored vocabulary and its global descriptors were made with: one
// of another descriptor kind is never reused (its stored rows mean other
// things).
nlohmann::json VocabularyOptionsJson(const RetrievalOptions& r) {
  const VocabularyOptions& o = r.vocabulary;
  return {{"descriptor", ToString(r.descriptor)},
          {"words", o.num_words},
          {"training_descriptors", o.training_descriptors},
          {"max_iterations", o.max_iterations},
          {"seed", o.seed}};
}

VisualVocabulary FromStored(const StoredVocabulary& stored) {
  VisualVocabulary v;
  v.words = Eigen::Map<const WordMatrix>(stored.data.data(), stored.rows, 128);
  v.trained_on_images = stored.trained_on_images;
  return v;
}

struct Vocabulary {
  VisualVocabulary words;
  int64_t id = 0;
  bool trained = false;  // by this run
};

// The stored vocabulary when it was trained the same way on at least
// 1 / retrain_growth of today's images; else a new one, trained on an
// even sample of every image's descriptors and stored.
Vocabulary LoadOrTrainVocabulary(WorkspaceDatabase& db,
                                 const std::vector<WorkspaceImage>& images,
                                 const RetrievalOptions& options,
                                 Progress& log) {
  const std::string how = VocabularyOptionsJson(options).dump();
  const int n = static_cast<int>(images.size());
  if (std::optional<StoredVocabulary> stored = db.ReadVocabulary()) {
    if (stored->cols == 128 && stored->rows > 0 && stored->options == how &&
        n <= options.retrain_growth * stored->trained_on_images) {
      log.Info("match: retrieval: reusing the workspace's vocabulary (" +
               std::to_string(stored->rows) + " words, trained on " +
               std::to_string(stored->trained_on_images) + " images)");
      return {FromStored(*stored), stored->vocabulary_id, false};
    }
    log.Info("match: retrieval: retraining the vocabulary (" +
             (stored->options != how
                  ? std::string("other options")
                  : "folder grew from " +
                        std::to_string(stored->trained_on_images) + " to " +
                        std::to_string(n) + " images") +
             ")");
  }
  const Stopwatch start;
  const int per_image = static_cast<int>(std::ceil(
      static_cast<double>(options.vocabulary.training_descriptors) / n));
  std::vector<Descriptors> samples;
  Eigen::Index total = 0;
  for (const WorkspaceImage& image : images) {
    samples.push_back(
        SampleDescriptorRows(db.ReadDescriptors(image.image_id), per_image));
    total += samples.back().rows();
  }
  if (total == 0) {
    throw InputError(db.folder() +
                     ": retrieval: no image of the workspace has features");
  }
  Descriptors sample(total, 128);
  Eigen::Index row = 0;
  for (const Descriptors& s : samples) {
    sample.middleRows(row, s.rows()) = s;
    row += s.rows();
  }
  Vocabulary v;
  v.words = TrainVocabulary(sample, options.vocabulary, n);
  v.trained = true;
  StoredVocabulary stored;
  stored.rows = static_cast<int>(v.words.words.rows());
  stored.cols = 128;
  stored.trained_on_images = n;
  stored.options = how;
  stored.data.assign(v.words.words.data(),
                     v.words.words.data() + v.words.words.size());
  v.id = db.WriteVocabulary(stored);
  log.Info("match: retrieval: trained a vocabulary of " +
           std::to_string(stored.rows) + " words on " + std::to_string(total) +
           " descriptors of " + std::to_string(n) + " images in " +
           std::to_string(static_cast<int>(start.Seconds() + 0.5)) + " s");
  return v;
}

// What is stored per image: word counts for a bag of words (the idf
// depends on the folder, so it is applied at retrieval), the descriptor
// itself for VLAD.
Eigen::VectorXf StoredRow(const Descriptors& descriptors,
                          const VisualVocabulary& vocabulary,
                          GlobalDescriptorKind kind) {
  return kind == GlobalDescriptorKind::kVlad
             ? ComputeVlad(descriptors, vocabulary)
             : ComputeWordCounts(descriptors, vocabulary);
}

// One row per image (in `images` order): stored rows of this vocabulary,
// the missing ones computed (a batch of images per transaction) and
// stored; then unit global descriptors (tf-idf over these images for a
// bag of words).
GlobalDescriptorMatrix GlobalDescriptors(
    WorkspaceDatabase& db, const std::vector<WorkspaceImage>& images,
    const Vocabulary& vocabulary, GlobalDescriptorKind kind, int num_threads,
    int* computed) {
  std::map<ImageId, std::vector<float>> stored =
      db.ReadGlobalDescriptors(vocabulary.id);
  const Eigen::Index dims = kind == GlobalDescriptorKind::kVlad
                                ? vocabulary.words.words.size()
                                : vocabulary.words.words.rows();
  GlobalDescriptorMatrix matrix(static_cast<Eigen::Index>(images.size()), dims);
  std::vector<size_t> missing;
  for (size_t i = 0; i < images.size(); ++i) {
    const auto it = stored.find(images[i].image_id);
    if (it != stored.end() &&
        static_cast<Eigen::Index>(it->second.size()) == dims) {
      matrix.row(i) =
          Eigen::Map<const Eigen::RowVectorXf>(it->second.data(), dims);
    } else {
      missing.push_back(i);
    }
  }
  *computed = static_cast<int>(missing.size());
  // Descriptors of a few images per thread in memory at a time.
  const size_t batch = 4 * static_cast<size_t>(std::max(1, num_threads));
  for (size_t begin = 0; begin < missing.size(); begin += batch) {
    const size_t count = std::min(batch, missing.size() - begin);
    std::vector<Descriptors> descriptors;
    for (size_t k = 0; k < count; ++k) {
      descriptors.push_back(
          db.ReadDescriptors(images[missing[begin + k]].image_id));
    }
    std::vector<std::pair<ImageId, std::vector<float>>> rows(count);
    ParallelFor(count, num_threads, [&](size_t k) {
      const Eigen::VectorXf row =
          StoredRow(descriptors[k], vocabulary.words, kind);
      rows[k] = {images[missing[begin + k]].image_id,
                 std::vector<float>(row.data(), row.data() + row.size())};
    });
    for (size_t k = 0; k < count; ++k) {
      matrix.row(missing[begin + k]) =
          Eigen::Map<const Eigen::RowVectorXf>(rows[k].second.data(), dims);
    }
    db.WriteGlobalDescriptors(vocabulary.id, rows);
  }
  return kind == GlobalDescriptorKind::kVlad ? matrix
                                             : TfIdfFromWordCounts(matrix);
}

// GPS positions and capture times from the EXIF the feature stage stored.
struct Metadata {
  std::vector<std::optional<GpsPosition>> positions;
  std::vector<std::optional<double>> times_s;
  std::vector<int> cameras;
  int with_gps = 0;
  int with_time = 0;
};

Metadata ReadMetadata(const std::vector<WorkspaceImage>& images) {
  Metadata m;
  for (const WorkspaceImage& image : images) {
    const nlohmann::json exif =
        nlohmann::json::parse(image.exif_json, nullptr, false);
    std::optional<GpsPosition> position;
    std::optional<double> time;
    if (exif.is_object()) {
      if (exif.contains("gps_latitude_deg") &&
          exif.contains("gps_longitude_deg")) {
        position = GpsPosition{exif["gps_latitude_deg"].get<double>(),
                               exif["gps_longitude_deg"].get<double>()};
      }
      if (exif.contains("capture_time_s")) {
        time = exif["capture_time_s"].get<double>();
      }
    }
    m.with_gps += position.has_value();
    m.with_time += time.has_value();
    m.positions.push_back(position);
    m.times_s.push_back(time);
    m.cameras.push_back(static_cast<int>(image.camera_id));
  }
  return m;
}

// Adds `extra` to `pairs`; returns how many were new.
int AddPairs(const IndexPairs& extra, std::set<std::pair<int, int>>* pairs) {
  int added = 0;
  for (const auto& p : extra) added += pairs->insert(p).second;
  return added;
}

// Each image with its neighbours ranked first + 1 .. end (0-based ranks
// [first, end)), as sorted pairs (i, j), i < j, less those in `taken`.
IndexPairs RankedPairs(const std::vector<std::vector<RetrievedImage>>& ranked,
                       size_t first, size_t end,
                       const std::set<std::pair<int, int>>& taken = {}) {
  std::set<std::pair<int, int>> pairs;
  for (size_t i = 0; i < ranked.size(); ++i) {
    for (size_t r = first; r < std::min(end, ranked[i].size()); ++r) {
      const int a = static_cast<int>(i), b = ranked[i][r].image;
      const std::pair<int, int> pair(std::min(a, b), std::max(a, b));
      if (taken.count(pair) == 0) pairs.insert(pair);
    }
  }
  return IndexPairs(pairs.begin(), pairs.end());
}

CandidatePairs SelectByRetrieval(WorkspaceDatabase& db,
                                 const std::vector<WorkspaceImage>& by_name,
                                 const RetrievalOptions& options,
                                 int num_threads, Progress& log) {
  const Stopwatch start;
  CandidatePairs result;
  result.used = PairSelection::kRetrieval;
  const Vocabulary vocabulary =
      LoadOrTrainVocabulary(db, by_name, options, log);
  const double vocabulary_s = start.Seconds();
  int computed = 0;
  const GlobalDescriptorMatrix descriptors = GlobalDescriptors(
      db, by_name, vocabulary, options.descriptor, num_threads, &computed);
  result.ranked = RetrieveNearestImages(
      descriptors,
      std::max({options.k, options.repair_depth * options.k, options.wide_k}),
      num_threads);
  result.neighbours = result.ranked;
  for (std::vector<RetrievedImage>& list : result.neighbours) {
    if (static_cast<int>(list.size()) > options.k) list.resize(options.k);
  }
  std::set<std::pair<int, int>> pairs;
  const int from_retrieval = AddPairs(
      RankedPairs(result.ranked, 0, static_cast<size_t>(options.k)), &pairs);
  int from_gps = 0, from_names = 0, from_times = 0;
  Metadata metadata;
  if (options.metadata_neighbours) {
    metadata = ReadMetadata(by_name);
    from_gps = AddPairs(
        GpsNeighbourPairs(metadata.positions, options.gps_neighbours), &pairs);
    std::vector<std::string> names;
    for (const WorkspaceImage& image : by_name) names.push_back(image.name);
    from_names =
        AddPairs(NameSequencePairs(names, options.sequence_overlap), &pairs);
    from_times =
        AddPairs(CaptureTimeSequencePairs(metadata.times_s, metadata.cameras,
                                          options.sequence_overlap),
                 &pairs);
  }
  result.pairs.assign(pairs.begin(), pairs.end());
  result.wide = RankedPairs(result.ranked, static_cast<size_t>(options.k),
                            static_cast<size_t>(options.wide_k), pairs);
  result.report = {{"k", options.k},
                   {"wide_k", options.wide_k},
                   {"wide_features", options.wide_features},
                   {"wide_pairs", result.wide.size()},
                   {"descriptor", ToString(options.descriptor)},
                   {"vocabulary",
                    {{"words", vocabulary.words.words.rows()},
                     {"trained_on_images", vocabulary.words.trained_on_images},
                     {"trained_now", vocabulary.trained},
                     {"seconds", vocabulary_s}}},
                   {"global_descriptors_computed", computed},
                   {"pairs_from_retrieval", from_retrieval},
                   {"pairs_added_by_gps", from_gps},
                   {"pairs_added_by_name_sequence", from_names},
                   {"pairs_added_by_capture_time", from_times},
                   {"images_with_gps", metadata.with_gps},
                   {"images_with_capture_time", metadata.with_time},
                   {"seconds", start.Seconds()}};
  log.Info("match: retrieval: " + std::to_string(from_retrieval) +
           " pairs from each image's " + std::to_string(options.k) +
           " nearest, " + std::to_string(from_gps) + " more from GPS, " +
           std::to_string(from_names + from_times) + " from sequences");
  return result;
}

}  // namespace

const char* ToString(PairSelection selection) {
  switch (selection) {
    case PairSelection::kExhaustive:
      return "exhaustive";
    case PairSelection::kSequential:
      return "sequential";
    case PairSelection::kRetrieval:
      return "retrieval";
    case PairSelection::kAuto:
      return "auto";
  }
  return "unknown";
}

std::optional<PairSelection> PairSelectionFromName(const std::string& name) {
  for (PairSelection s :
       {PairSelection::kExhaustive, PairSelection::kSequential,
        PairSelection::kRetrieval, PairSelection::kAuto}) {
    if (name == ToString(s)) return s;
  }
  return std::nullopt;
}

std::string RetrievalOptions::Check() const {
  if (k < 1) return "--retrieval-k must be >= 1";
  if (retrain_growth < 1) return "vocabulary retrain growth must be >= 1";
  if (gps_neighbours < 1) return "GPS neighbours must be >= 1";
  if (sequence_overlap < 1) return "sequence overlap must be >= 1";
  if (expansion_min_inliers < 0) return "query expansion inliers must be >= 0";
  if (expansion_max_per_image < 1) {
    return "query expansion pairs per image must be >= 1";
  }
  if (repair_depth < 0) return "repair depth must be >= 0";
  if (repair_rounds < 0) return "repair rounds must be >= 0";
  if (link_min_inliers < 1) return "link inliers must be >= 1";
  if (wide_k != 0 && wide_k <= k) {
    return "--wide-k must be 0 (off) or more than --retrieval-k";
  }
  if (wide_features < 0) return "--wide-features must be >= 0";
  return vocabulary.Check();
}

bool AutoChoosesExhaustive(int num_images, int retrieval_k) {
  return num_images - 1 <= 2 * retrieval_k;
}

CandidatePairs SelectCandidatePairs(WorkspaceDatabase& db,
                                    const std::vector<WorkspaceImage>& by_name,
                                    PairSelection selection, int overlap,
                                    const RetrievalOptions& retrieval,
                                    int num_threads, Progress& log) {
  const int n = static_cast<int>(by_name.size());
  PairSelection used = selection;
  if (selection == PairSelection::kAuto) {
    used = AutoChoosesExhaustive(n, retrieval.k) ? PairSelection::kExhaustive
                                                 : PairSelection::kRetrieval;
    log.Info(std::string("match: auto: ") + std::to_string(n) + " images, so " +
             ToString(used) + " (exhaustive up to " +
             std::to_string(2 * retrieval.k + 1) +
             " images at k = " + std::to_string(retrieval.k) + ")");
  }
  if (used == PairSelection::kRetrieval && n >= 2) {
    return SelectByRetrieval(db, by_name, retrieval, num_threads, log);
  }
  CandidatePairs result;
  result.used =
      used == PairSelection::kRetrieval ? PairSelection::kExhaustive : used;
  result.pairs = result.used == PairSelection::kSequential
                     ? SequentialPairs(n, overlap)
                     : ExhaustivePairs(n);
  return result;
}

IndexPairs QueryExpansionPairs(
    const std::vector<std::vector<RetrievedImage>>& neighbours,
    const std::vector<std::tuple<int, int, int>>& inliers,
    const IndexPairs& selected, const RetrievalOptions& options) {
  if (options.expansion_min_inliers <= 0) return {};
  const std::set<std::pair<int, int>> have(selected.begin(), selected.end());
  std::map<int, std::vector<int>> strong;  // image -> solid partners
  for (const auto& [i, j, count] : inliers) {
    if (count < options.expansion_min_inliers) continue;
    strong[i].push_back(j);
    strong[j].push_back(i);
  }
  std::set<std::pair<int, int>> added;
  for (const auto& [a, partners] : strong) {
    // Candidate -> (votes, best similarity to a partner).
    std::map<int, std::pair<int, float>> candidates;
    for (int b : partners) {
      for (const RetrievedImage& c : neighbours.at(b)) {
        const std::pair<int, int> pair(std::min(a, c.image),
                                       std::max(a, c.image));
        if (c.image == a || have.count(pair)) continue;
        auto& [votes, similarity] = candidates[c.image];
        ++votes;
        similarity = std::max(similarity, c.similarity);
      }
    }
    std::vector<std::tuple<int, float, int>> ranked;  // -votes, -sim, image
    for (const auto& [c, score] : candidates) {
      ranked.emplace_back(-score.first, -score.second, c);
    }
    std::sort(ranked.begin(), ranked.end());
    const size_t keep =
        std::min<size_t>(ranked.size(), options.expansion_max_per_image);
    for (size_t r = 0; r < keep; ++r) {
      const int c = std::get<2>(ranked[r]);
      added.emplace(std::min(a, c), std::max(a, c));
    }
  }
  return IndexPairs(added.begin(), added.end());
}

IndexPairs ConnectivityRepairPairs(
    int num_images, const std::vector<std::vector<RetrievedImage>>& ranked,
    const std::vector<std::tuple<int, int, int>>& inliers,
    const IndexPairs& selected, const RetrievalOptions& options,
    const std::set<int>& unplaced, int* parts) {
  std::vector<int> parent(num_images);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [i, j, count] : inliers) {
    if (count < options.link_min_inliers) continue;
    const int a = find(i), b = find(j);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::map<int, int> size;  // root -> images
  for (int i = 0; i < num_images; ++i) ++size[find(i)];
  if (parts != nullptr) *parts = static_cast<int>(size.size());
  if ((size.size() <= 1 && unplaced.empty()) || options.repair_depth <= 0) {
    return {};
  }
  int largest = size.begin()->first;  // ties: the part of the lowest image
  for (const auto& [root, count] : size) {
    if (count > size[largest]) largest = root;
  }
  const std::set<std::pair<int, int>> have(selected.begin(), selected.end());
  std::set<std::pair<int, int>> added;
  const size_t depth = static_cast<size_t>(options.repair_depth) * options.k;
  for (int i = 0; i < num_images && i < static_cast<int>(ranked.size()); ++i) {
    const bool left_out = unplaced.count(i) > 0;
    if (find(i) == largest && !left_out) continue;
    int taken = 0;
    for (size_t r = 0; r < ranked[i].size() && r < depth && taken < options.k;
         ++r) {
      const int c = ranked[i][r].image;
      const bool elsewhere =
          left_out ? unplaced.count(c) == 0 : find(c) != find(i);
      if (c == i || !elsewhere) continue;
      const std::pair<int, int> pair(std::min(i, c), std::max(i, c));
      if (have.count(pair) || !added.insert(pair).second) continue;
      ++taken;
    }
  }
  return IndexPairs(added.begin(), added.end());
}

}  // namespace vantage
