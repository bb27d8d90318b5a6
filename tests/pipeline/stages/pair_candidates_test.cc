// Pair selection on workspaces of synthetic features with known overlaps
// (tests/support/synthetic_views.h): retrieval finds the true neighbours
// and no unrelated pair, the vocabulary is trained once and reused (and
// retrained once the folder has more than doubled), auto picks the
// documented matcher at each size, GPS and sequence neighbours come from
// the stored EXIF.
#include "pipeline/stages/pair_candidates.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "features/retrieval/pair_selection.h"
#include "tests/pipeline/stages/pipeline_test_util.h"
#include "tests/support/synthetic_views.h"

namespace vantage::testing {
namespace {

// Adds images [begin, end) of `descriptors` as "scene<s>/img<ii>.jpg" (or
// with `name` when given), with `exif` as their stored EXIF JSON.
void AddImages(const std::string& ws, const std::vector<Descriptors>& d,
               int begin, int end, const RingWorldOptions& world,
               const std::string& exif = "{}") {
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate);
  const bool first = db.ReadCameras().empty();
  WorkspaceCamera camera;
  camera.camera.camera_id = 1;
  camera.camera.model = CameraModelId::kSimpleRadial;
  camera.camera.width = 640;
  camera.camera.height = 480;
  camera.camera.params = {600, 320, 240, 0};
  for (int i = begin; i < end; ++i) {
    ImageFeatures features;
    features.descriptors = d[i];
    features.keypoints.resize(d[i].rows());
    WorkspaceImage image;
    // Scene and ring index scrambled in the name order, so that the name
    // order says nothing about the overlaps.
    char name[64];
    std::snprintf(name, sizeof(name), "img%03d.jpg",
                  (i * 37) % (world.scenes * world.images_per_scene));
    image.name = name;
    image.camera_id = 1;
    image.width = 640;
    image.height = 480;
    image.exif_json = exif;
    db.AddImage(first && i == begin ? &camera : nullptr, image, features);
  }
}

std::vector<WorkspaceImage> ByName(WorkspaceDatabase& db) {
  std::vector<WorkspaceImage> images = db.ReadImages();
  std::sort(images.begin(), images.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  return images;
}

// The world index of an image from its name's position (see AddImages).
int WorldIndex(const WorkspaceImage& image, const RingWorldOptions& world) {
  const int n = world.scenes * world.images_per_scene;
  const int scrambled = std::stoi(image.name.substr(3, 3));
  for (int i = 0; i < n; ++i) {
    if ((i * 37) % n == scrambled) return i;
  }
  return -1;
}

// The default descriptor (a bag of words) on a vocabulary sized for the
// synthetic world: more words (1,024) than an image has descriptors (750),
// as a bag of words needs, on ~6 training descriptors a word (the world
// has 6,000 distinct surface points).
RetrievalOptions SmallRetrieval(int k) {
  RetrievalOptions r;
  r.k = k;
  r.descriptor = GlobalDescriptorKind::kBagOfWords;
  r.vocabulary.num_words = 1024;
  r.vocabulary.training_descriptors = 6144;
  r.vocabulary.max_iterations = 10;  // the test's time; words settle by then
  return r;
}

class PairCandidatesTest : public ::testing::Test {
 protected:
  CandidatePairs Select(const std::string& ws, PairSelection selection,
                        const RetrievalOptions& retrieval) {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
    Progress quiet("match", "pairs", 0, log_, ProgressMode::kQuiet);
    return SelectCandidatePairs(db, ByName(db), selection, 10, retrieval, 2,
                                quiet);
  }
  TempDir dir_;
  std::ostringstream log_;
  RingWorldOptions world_;
  std::vector<Descriptors> images_ = MakeRingWorld(world_);
};

TEST_F(PairCandidatesTest, RetrievalPairsAreTheTrueNeighbours) {
  const std::string ws = dir_.Sub("ws");
  AddImages(ws, images_, 0, 30, world_);
  RetrievalOptions r = SmallRetrieval(2);
  r.metadata_neighbours = false;  // the numbered names are a sequence
  const CandidatePairs c = Select(ws, PairSelection::kRetrieval, r);
  EXPECT_EQ(c.used, PairSelection::kRetrieval);
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  const std::vector<WorkspaceImage> by_name = ByName(db);
  // Each image's two nearest are its ring neighbours at distance 1: the
  // union is the 30 edges of the three rings, nothing unrelated.
  ASSERT_EQ(c.pairs.size(), 30u);
  for (const auto& [i, j] : c.pairs) {
    EXPECT_EQ(RingDistance(world_, WorldIndex(by_name[i], world_),
                           WorldIndex(by_name[j], world_)),
              1)
        << by_name[i].name << " " << by_name[j].name;
  }
  EXPECT_EQ(c.report["pairs_from_retrieval"], 30);
  EXPECT_EQ(c.report["pairs_added_by_gps"], 0);
}

// Wide matching's pairs: each image's neighbours ranked k + 1 .. wide_k,
// less the pairs already selected: here the ring neighbours at distance 2.
TEST_F(PairCandidatesTest, WidePairsAreTheNextRanksBeyondK) {
  const std::string ws = dir_.Sub("ws");
  AddImages(ws, images_, 0, 30, world_);
  RetrievalOptions r = SmallRetrieval(2);
  r.metadata_neighbours = false;
  r.wide_k = 4;
  const CandidatePairs c = Select(ws, PairSelection::kRetrieval, r);
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  const std::vector<WorkspaceImage> by_name = ByName(db);
  ASSERT_EQ(c.pairs.size(), 30u);
  ASSERT_EQ(c.wide.size(), 30u);
  EXPECT_TRUE(std::is_sorted(c.wide.begin(), c.wide.end()));
  for (const auto& [i, j] : c.wide) {
    EXPECT_LT(i, j);
    EXPECT_EQ(RingDistance(world_, WorldIndex(by_name[i], world_),
                           WorldIndex(by_name[j], world_)),
              2)
        << by_name[i].name << " " << by_name[j].name;
    EXPECT_FALSE(std::binary_search(c.pairs.begin(), c.pairs.end(),
                                    std::make_pair(i, j)));
  }
  EXPECT_EQ(c.report["wide_pairs"], 30);
  r.wide_k = 2;  // not beyond k
  EXPECT_FALSE(r.Check().empty());
}

TEST_F(PairCandidatesTest, TrainedOnceThenReusedUntilTheFolderDoubles) {
  const std::string ws = dir_.Sub("ws");
  AddImages(ws, images_, 0, 10, world_);
  const RetrievalOptions r = SmallRetrieval(2);
  const CandidatePairs first = Select(ws, PairSelection::kRetrieval, r);
  EXPECT_TRUE(first.report["vocabulary"]["trained_now"].get<bool>());
  EXPECT_EQ(first.report["global_descriptors_computed"], 10);
  int64_t id = 0;
  {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
    const std::optional<StoredVocabulary> v = db.ReadVocabulary();
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(v->rows, r.vocabulary.num_words);
    EXPECT_EQ(v->trained_on_images, 10);
    id = v->vocabulary_id;
  }
  const CandidatePairs again = Select(ws, PairSelection::kRetrieval, r);
  EXPECT_FALSE(again.report["vocabulary"]["trained_now"].get<bool>());
  EXPECT_EQ(again.report["global_descriptors_computed"], 0);
  EXPECT_EQ(again.pairs, first.pairs);

  // Twice the images: still the same vocabulary, descriptors of the new
  // images only.
  AddImages(ws, images_, 10, 20, world_);
  const CandidatePairs grown = Select(ws, PairSelection::kRetrieval, r);
  EXPECT_FALSE(grown.report["vocabulary"]["trained_now"].get<bool>());
  EXPECT_EQ(grown.report["global_descriptors_computed"], 10);
  // More than twice: retrained, every descriptor redone.
  AddImages(ws, images_, 20, 21, world_);
  const CandidatePairs retrained = Select(ws, PairSelection::kRetrieval, r);
  EXPECT_TRUE(retrained.report["vocabulary"]["trained_now"].get<bool>());
  EXPECT_EQ(retrained.report["global_descriptors_computed"], 21);
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  EXPECT_GT(db.ReadVocabulary()->vocabulary_id, id);
  EXPECT_EQ(db.ReadVocabulary()->trained_on_images, 21);
  EXPECT_TRUE(db.ReadGlobalDescriptors(id).empty());

  // Another descriptor kind never reuses the stored words.
  RetrievalOptions vlad = r;
  vlad.descriptor = GlobalDescriptorKind::kVlad;
  vlad.vocabulary.num_words = 16;
  const CandidatePairs other = Select(ws, PairSelection::kRetrieval, vlad);
  EXPECT_TRUE(other.report["vocabulary"]["trained_now"].get<bool>());
  EXPECT_EQ(other.report["descriptor"], "vlad");
}

TEST_F(PairCandidatesTest, AutoPicksExhaustiveUpTo2kPlus1Images) {
  EXPECT_TRUE(AutoChoosesExhaustive(21, 10));
  EXPECT_FALSE(AutoChoosesExhaustive(22, 10));
  EXPECT_TRUE(AutoChoosesExhaustive(2, 1));
  EXPECT_FALSE(AutoChoosesExhaustive(4, 1));
  const int k = 3;
  const std::string ws = dir_.Sub("ws");
  AddImages(ws, images_, 0, 2 * k + 1, world_);
  const CandidatePairs small =
      Select(ws, PairSelection::kAuto, SmallRetrieval(k));
  EXPECT_EQ(small.used, PairSelection::kExhaustive);
  EXPECT_EQ(small.pairs, ExhaustivePairs(2 * k + 1));
  AddImages(ws, images_, 2 * k + 1, 2 * k + 2, world_);
  const CandidatePairs large =
      Select(ws, PairSelection::kAuto, SmallRetrieval(k));
  EXPECT_EQ(large.used, PairSelection::kRetrieval);
  EXPECT_LT(large.pairs.size(), ExhaustivePairs(2 * k + 2).size());
}

TEST_F(PairCandidatesTest, GpsFromTheStoredExifAddsCandidates) {
  const std::string ws = dir_.Sub("ws");
  // Every image at one (rounded) position: GPS pairs each image with the
  // images next to it in name order, whatever they show.
  AddImages(ws, images_, 0, 30, world_,
            R"({"present":true,"gps_latitude_deg":55.7,)"
            R"("gps_longitude_deg":13.19})");
  RetrievalOptions r = SmallRetrieval(2);
  r.gps_neighbours = 2;
  const CandidatePairs c = Select(ws, PairSelection::kRetrieval, r);
  EXPECT_EQ(c.report["images_with_gps"], 30);
  EXPECT_GT(c.report["pairs_added_by_gps"].get<int>(), 0);
  for (int i = 0; i + 1 < 30; ++i) {
    EXPECT_TRUE(
        std::count(c.pairs.begin(), c.pairs.end(), std::make_pair(i, i + 1)))
        << i;
  }
  r.metadata_neighbours = false;
  EXPECT_EQ(Select(ws, PairSelection::kRetrieval, r).pairs.size(), 30u);
}

TEST(QueryExpansionTest, SolidPartnersBringTheirNeighbours) {
  // 0-1 verified with 200 inliers, 0-2 with 20; 1's neighbours are 0, 3,
  // 4; 2's are 5. Image 0 gains 3 and 4, not 5.
  std::vector<std::vector<RetrievedImage>> neighbours(6);
  neighbours[1] = {{0, 0.9f}, {3, 0.8f}, {4, 0.7f}};
  neighbours[2] = {{5, 0.9f}};
  RetrievalOptions options;
  options.expansion_min_inliers = 100;
  const IndexPairs selected = {{0, 1}, {0, 2}, {1, 3}};
  const IndexPairs more = QueryExpansionPairs(
      neighbours, {{0, 1, 200}, {0, 2, 20}}, selected, options);
  EXPECT_EQ(more, (IndexPairs{{0, 3}, {0, 4}}));
  options.expansion_max_per_image = 1;  // the most similar only
  EXPECT_EQ(QueryExpansionPairs(neighbours, {{0, 1, 200}}, selected, options),
            (IndexPairs{{0, 3}}));
  options.expansion_min_inliers = 0;  // off
  EXPECT_TRUE(QueryExpansionPairs(neighbours, {{0, 1, 200}}, selected, options)
                  .empty());
}

// Six images: 0-1-2 linked by strong pairs, 3-4 by another, 5 alone.
// Images outside the largest part get pairs with their highest-ranked
// images of other parts, k at most, no pair already selected; with one
// part nothing is added, unless the mapper left images out.
TEST(ConnectivityRepairTest, PairsOnlyTheImagesOutsideTheLargestPart) {
  std::vector<std::vector<RetrievedImage>> ranked(6);
  ranked[3] = {{4, 0.9f}, {0, 0.5f}, {1, 0.4f}, {2, 0.3f}};
  ranked[4] = {{3, 0.9f}, {2, 0.6f}};
  ranked[5] = {{1, 0.8f}, {3, 0.7f}, {0, 0.2f}};
  ranked[0] = {{1, 0.9f}, {5, 0.1f}};
  RetrievalOptions options;
  options.k = 2;
  options.link_min_inliers = 50;
  const std::vector<std::tuple<int, int, int>> inliers = {
      {0, 1, 300}, {1, 2, 80}, {3, 4, 90}, {2, 5, 20}};  // 2-5: too weak
  const IndexPairs selected = {{0, 1}, {1, 2}, {3, 4}, {2, 5}, {0, 3}};
  int parts = 0;
  const IndexPairs more = ConnectivityRepairPairs(6, ranked, inliers, selected,
                                                  options, {}, &parts);
  EXPECT_EQ(parts, 3);
  // 3: 0 is selected already, so 1 and 2 (k = 2); 4: 2; 5: 1 and 3.
  EXPECT_EQ(more, (IndexPairs{{1, 3}, {1, 5}, {2, 3}, {2, 4}, {3, 5}}));
  // Connected: nothing, unless the mapper left 4 out of its model.
  const std::vector<std::tuple<int, int, int>> linked = {
      {0, 1, 300}, {1, 2, 80}, {3, 4, 90}, {2, 5, 60}, {0, 3, 70}};
  EXPECT_TRUE(
      ConnectivityRepairPairs(6, ranked, linked, selected, options).empty());
  EXPECT_EQ(ConnectivityRepairPairs(6, ranked, linked, selected, options, {4}),
            (IndexPairs{{2, 4}}));  // 3 (in the model) is paired already
  options.repair_depth = 0;         // off
  EXPECT_TRUE(
      ConnectivityRepairPairs(6, ranked, inliers, selected, options).empty());
}

}  // namespace
}  // namespace vantage::testing
