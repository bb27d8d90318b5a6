// The matching stage on real (downscaled) fountain images: identical
// results for a repeated run and for any thread count, resuming, options.
#include "pipeline/stages/matching_stage.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <Eigen/Geometry>

#include "pipeline/stages/feature_stage.h"
#include "tests/pipeline/stages/pipeline_test_util.h"

namespace vantage::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kSide = 800;
constexpr int kImages = 5;

// One workspace with features of five small fountain images and known
// intrinsics, extracted once for all tests of this file; each test matches
// in its own copy.
class MatchingStageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    if (!WriteSmallFountain(dir_->Sub("images"), kImages, kSide)) return;
    FeatureStageOptions options;
    options.image_dir = dir_->Sub("images");
    options.workspace = dir_->Sub("features");
    std::array<double, 4> k{};
    std::istringstream in(SmallFountainIntrinsics(kSide));
    char comma;
    in >> k[0] >> comma >> k[1] >> comma >> k[2] >> comma >> k[3];
    options.camera.intrinsics = k;
    options.camera.model = CameraModelId::kPinhole;
    options.progress = ProgressMode::kQuiet;
    std::ostringstream log;
    RunFeatureStage(options, log);
    ready_ = true;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!ready_) {
      GTEST_SKIP() << "fountain-P11 not found under " << VANTAGE_SHARED_DATASETS
                   << "/strecha; skipping";
    }
  }

  // A fresh copy of the extracted workspace.
  std::string CopyWorkspace(const std::string& name) {
    const std::string copy = dir_->Sub(name);
    fs::remove_all(copy);
    fs::copy(dir_->Sub("features"), copy);
    return copy;
  }

  static MatchingStageOptions Options(const std::string& ws, int threads) {
    MatchingStageOptions options;
    options.workspace = ws;
    options.num_threads = threads;
    options.batch_size = 4;  // several batches even for 10 pairs
    options.progress = ProgressMode::kQuiet;
    return options;
  }

  // Each image with the next `overlap` in name order.
  static MatchingStageOptions Sequential(const std::string& ws, int overlap) {
    MatchingStageOptions options = Options(ws, 2);
    options.selection = PairSelection::kSequential;
    options.overlap = overlap;
    return options;
  }

  static TempDir* dir_;
  static bool ready_;
};

TempDir* MatchingStageTest::dir_ = nullptr;
bool MatchingStageTest::ready_ = false;

TEST_F(MatchingStageTest, VerifiesRealPairsWithTheEssentialMatrix) {
  const std::string ws = CopyWorkspace("real");
  std::ostringstream log;
  const MatchingStageSummary s = RunMatchingStage(Options(ws, 2), log);
  EXPECT_EQ(s.pairs_selected, kImages * (kImages - 1) / 2);
  EXPECT_EQ(s.pairs_tried, s.pairs_selected);
  // Neighbouring fountain views overlap heavily: at least the four
  // consecutive pairs must verify, with known intrinsics as calibrated.
  EXPECT_GE(s.pairs_verified, kImages - 1);
  EXPECT_GE(s.pairs_by_type.count("calibrated")
                ? s.pairs_by_type.at("calibrated")
                : 0,
            kImages - 1);
  EXPECT_GT(s.total_inliers, 100 * (kImages - 1));
  EXPECT_LE(s.total_inliers, s.total_matches);
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  const std::optional<TwoViewGeometry> g =
      db.ReadTwoViewGeometry(PairIdFromImageIds(1, 2));
  ASSERT_TRUE(g.has_value());
  EXPECT_TRUE(g->has_relative_pose);
  EXPECT_NEAR(g->t.norm(), 1.0, 1e-9);
}

// Wide matching: the pairs beyond each image's nearest k compare only the
// strongest features (stored first), the nearest k every feature.
TEST_F(MatchingStageTest, WidePairsCompareOnlyTheStrongestFeatures) {
  const std::string ws = CopyWorkspace("wide");
  MatchingStageOptions options = Options(ws, 2);
  options.selection = PairSelection::kRetrieval;
  options.retrieval.k = 1;
  options.retrieval.wide_k = 4;
  options.retrieval.wide_features = 400;
  options.retrieval.metadata_neighbours = false;
  options.retrieval.repair_depth = 0;
  std::ostringstream log;
  const MatchingStageSummary s = RunMatchingStage(options, log);
  // Each image's nearest (at most 5 pairs), the rest of the 10 wide.
  EXPECT_GT(s.pairs_from_wide, 0);
  EXPECT_EQ(s.pairs_selected, kImages * (kImages - 1) / 2);
  EXPECT_EQ(s.pairs_tried, s.pairs_selected);
  // The nearest-k pairs alone, as listed by the same selection.
  MatchingStageOptions nearest = options;
  nearest.retrieval.wide_k = 0;
  nearest.list_pairs_path = dir_->Sub("nearest-pairs.txt");
  RunMatchingStage(nearest, log);
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  std::map<std::string, ImageId> id_of;
  for (const WorkspaceImage& image : db.ReadImages()) {
    id_of[image.name] = image.image_id;
  }
  std::set<PairId> nearest_ids;
  std::ifstream list(nearest.list_pairs_path);
  for (std::string a, b; list >> a >> b;) {
    nearest_ids.insert(PairIdFromImageIds(id_of.at(a), id_of.at(b)));
  }
  EXPECT_EQ(nearest_ids.size(),
            static_cast<size_t>(s.pairs_selected - s.pairs_from_wide));
  int wide_with_matches = 0;
  for (const PairSummary& pair : db.ReadPairSummaries()) {
    uint32_t largest = 0;
    const std::vector<FeatureMatch> matches = db.ReadMatches(pair.pair_id);
    for (const FeatureMatch& m : matches) {
      largest = std::max({largest, m.idx1, m.idx2});
    }
    if (nearest_ids.count(pair.pair_id)) {
      EXPECT_GE(largest, 400u) << "a nearest pair matched every feature";
    } else {
      EXPECT_LT(largest, 400u) << "a wide pair compares the first 400 only";
      wide_with_matches += !matches.empty();
    }
  }
  EXPECT_GT(wide_with_matches, 0);
  EXPECT_GE(s.pairs_verified, kImages - 1);
}

// Asked for where it cannot apply (auto takes exhaustive for 5 images),
// wide matching says so instead of silently doing nothing.
TEST_F(MatchingStageTest, WideMatchingWithoutRetrievalSaysItHasNoEffect) {
  const std::string ws = CopyWorkspace("wide-exhaustive");
  MatchingStageOptions options = Options(ws, 2);
  options.retrieval.wide_k = 20;
  options.progress = ProgressMode::kLines;
  std::ostringstream log;
  const MatchingStageSummary s = RunMatchingStage(options, log);
  EXPECT_EQ(s.selection_used, PairSelection::kExhaustive);
  EXPECT_EQ(s.pairs_from_wide, 0);
  EXPECT_NE(log.str().find("--wide-k has no effect: the pairs are exhaustive"),
            std::string::npos)
      << log.str();
}

TEST_F(MatchingStageTest, ResultsAreIdenticalForRepeatsAndThreadCounts) {
  const std::string one = CopyWorkspace("threads1");
  const std::string two = CopyWorkspace("threads2");
  const std::string again = CopyWorkspace("threads2_again");
  std::ostringstream log;
  RunMatchingStage(Options(one, 1), log);
  RunMatchingStage(Options(two, 2), log);
  RunMatchingStage(Options(again, 2), log);
  const std::string dump = DumpWorkspace(one);
  EXPECT_NE(dump.find("geometry 2"), std::string::npos);  // not all empty
  EXPECT_EQ(FirstDifference(dump, DumpWorkspace(two)), "");
  EXPECT_EQ(FirstDifference(dump, DumpWorkspace(again)), "");
}

TEST_F(MatchingStageTest, SecondRunSkipsEveryPairAndChangesNothing) {
  const std::string ws = CopyWorkspace("resume");
  std::ostringstream log;
  const MatchingStageSummary first = RunMatchingStage(Options(ws, 2), log);
  const std::string dump = DumpWorkspace(ws);
  std::ostringstream second_log;
  const MatchingStageSummary second =
      RunMatchingStage(Options(ws, 2), second_log);
  EXPECT_EQ(second.pairs_tried, 0);
  EXPECT_EQ(second.pairs_skipped, first.pairs_selected);
  EXPECT_EQ(second.pairs_verified, first.pairs_verified);
  EXPECT_EQ(second.total_inliers, first.total_inliers);
  EXPECT_EQ(FirstDifference(dump, DumpWorkspace(ws)), "");
}

// Track closure: with each image matched only with the next, the pairs
// two apart are chained through the image between them and verified from
// those tracks alone. Their relative poses must be the ones matching the
// pair whole gives.
TEST_F(MatchingStageTest, ClosurePairsAgreeWithMatchingThePairWhole) {
  const std::string ws = CopyWorkspace("closure");
  std::ostringstream log;
  MatchingStageOptions sequential = Sequential(ws, 1);
  const MatchingStageSummary s = RunMatchingStage(sequential, log);
  EXPECT_GE(s.pairs_from_closure, kImages - 2) << log.str();
  EXPECT_EQ(s.pairs_selected, kImages - 1 + s.pairs_from_closure);
  const std::string whole = CopyWorkspace("closure_whole");
  RunMatchingStage(Options(whole, 2), log);  // exhaustive, every pair whole
  WorkspaceDatabase closure_db(ws, WorkspaceDatabase::OpenMode::kExisting);
  WorkspaceDatabase whole_db(whole, WorkspaceDatabase::OpenMode::kExisting);
  for (ImageId a = 1; a + 2 <= kImages; ++a) {
    const PairId id = PairIdFromImageIds(a, a + 2);
    const std::optional<TwoViewGeometry> c = closure_db.ReadTwoViewGeometry(id);
    const std::optional<TwoViewGeometry> w = whole_db.ReadTwoViewGeometry(id);
    ASSERT_TRUE(c && w) << a;
    ASSERT_TRUE(c->has_relative_pose && w->has_relative_pose) << a;
    EXPECT_GE(static_cast<int>(c->inlier_matches.size()), 15) << a;
    // The closure's correspondences are a subset of what the whole pair
    // finds, so its inliers are fewer.
    EXPECT_LT(c->inlier_matches.size(), w->inlier_matches.size()) << a;
    const double angle_deg =
        Eigen::AngleAxisd(c->R * w->R.transpose()).angle() * 180 / M_PI;
    EXPECT_LT(angle_deg, 0.5) << a;
    EXPECT_GT(c->t.dot(w->t), std::cos(2 * M_PI / 180)) << a;
  }
  // A selection that asks for a chained pair matches it whole, and the
  // whole match replaces the chained one (a connectivity repair needs the
  // correspondences only matching finds).
  MatchingStageOptions exhaustive = Options(ws, 2);
  const MatchingStageSummary e = RunMatchingStage(exhaustive, log);
  EXPECT_EQ(e.pairs_tried, s.pairs_from_closure + (kImages * (kImages - 1) / 2 -
                                                   s.pairs_selected));
  {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
    const std::optional<TwoViewGeometry> g =
        db.ReadTwoViewGeometry(PairIdFromImageIds(1, 3));
    WorkspaceDatabase whole_db(whole, WorkspaceDatabase::OpenMode::kExisting);
    const std::optional<TwoViewGeometry> w =
        whole_db.ReadTwoViewGeometry(PairIdFromImageIds(1, 3));
    ASSERT_TRUE(g && w);
    EXPECT_EQ(g->risks & kRiskChained, 0u);
    EXPECT_EQ(g->inlier_matches.size(), w->inlier_matches.size());
  }
  // Off: the same selection adds nothing.
  const std::string off = CopyWorkspace("closure_off");
  sequential.workspace = off;
  sequential.closure.min_shared_tracks = 0;
  EXPECT_EQ(RunMatchingStage(sequential, log).pairs_selected, kImages - 1);
}

TEST_F(MatchingStageTest, SequentialThenExhaustiveAddsOnlyTheMissingPairs) {
  const std::string ws = CopyWorkspace("sequential");
  std::ostringstream log;
  MatchingStageOptions sequential = Sequential(ws, 1);
  sequential.closure.min_shared_tracks = 0;  // the sequence's pairs only
  const MatchingStageSummary s = RunMatchingStage(sequential, log);
  EXPECT_EQ(s.pairs_selected, kImages - 1);
  const MatchingStageSummary e = RunMatchingStage(Options(ws, 2), log);
  EXPECT_EQ(e.pairs_skipped, kImages - 1);
  EXPECT_EQ(e.pairs_tried, kImages * (kImages - 1) / 2 - (kImages - 1));
  // Adding pairs later gives the same workspace as matching them at once.
  const std::string at_once = CopyWorkspace("at_once");
  RunMatchingStage(Options(at_once, 1), log);
  EXPECT_EQ(FirstDifference(DumpWorkspace(ws), DumpWorkspace(at_once)), "");
}

TEST_F(MatchingStageTest, ChangedMatchingOptionsRedoEveryPair) {
  const std::string ws = CopyWorkspace("changed");
  std::ostringstream log;
  const MatchingStageSummary first = RunMatchingStage(Options(ws, 2), log);
  MatchingStageOptions stricter = Options(ws, 2);
  stricter.match.ratio = 0.6;
  std::ostringstream changed_log;
  const MatchingStageSummary second = RunMatchingStage(stricter, changed_log);
  EXPECT_EQ(second.options_changed, "ratio 0.8 -> 0.6");
  EXPECT_NE(changed_log.str().find("cleared the stored matches"),
            std::string::npos)
      << changed_log.str();
  EXPECT_EQ(second.pairs_tried, first.pairs_selected);
  EXPECT_LT(second.total_matches, first.total_matches);  // a stricter test
}

// Not on the fountain: a workspace written directly, with a featureless
// image (a blank wall, a lens cap) among two that have features.
TEST(MatchingStage, ImagesWithoutFeaturesGiveUnverifiedPairs) {
  TempDir dir;
  const std::string ws = dir.Sub("ws");
  {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate);
    WorkspaceCamera camera;
    camera.camera.camera_id = 1;
    camera.camera.model = CameraModelId::kSimpleRadial;
    camera.camera.width = 640;
    camera.camera.height = 480;
    camera.camera.params = {768, 320, 240, 0};
    ImageFeatures some;
    for (int i = 0; i < 40; ++i) {
      Keypoint k;
      k.x = 10.0f + 15 * i;
      k.y = 20.0f + 11 * i;
      some.keypoints.push_back(k);
    }
    some.descriptors.setConstant(40, 128, 0);
    for (int i = 0; i < 40; ++i) some.descriptors(i, i % 128) = 200;
    for (const char* name : {"a.jpg", "b.jpg", "blank.jpg"}) {
      WorkspaceImage image;
      image.name = name;
      image.camera_id = 1;
      image.width = 640;
      image.height = 480;
      image.exif_json = "{}";
      const bool blank = std::string(name) == "blank.jpg";
      db.AddImage(image.name == "a.jpg" ? &camera : nullptr, image,
                  blank ? ImageFeatures() : some);
    }
  }
  MatchingStageOptions options;
  options.workspace = ws;
  options.progress = ProgressMode::kQuiet;
  std::ostringstream log;
  const MatchingStageSummary s = RunMatchingStage(options, log);
  EXPECT_EQ(s.pairs_tried, 3);
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  for (ImageId other : {1u, 2u}) {
    const PairId pair = PairIdFromImageIds(other, 3);
    EXPECT_TRUE(db.ReadMatches(pair).empty());
    const std::optional<TwoViewGeometry> g = db.ReadTwoViewGeometry(pair);
    ASSERT_TRUE(g.has_value());
    EXPECT_TRUE(g->inlier_matches.empty());
    EXPECT_NE(g->type, TwoViewGeometryType::kCalibrated);
    EXPECT_NE(g->type, TwoViewGeometryType::kUncalibrated);
  }
}

TEST_F(MatchingStageTest, MatchCommandRefusesAMissingWorkspace) {
  const ChildResult run = RunVantage({"match", "-w", dir_->Sub("nothing")});
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("vantage features"), std::string::npos) << run.out;
}

TEST_F(MatchingStageTest, MatchCommandPrintsTheSummaryAndWritesTheReport) {
  const std::string ws = CopyWorkspace("command");
  const ChildResult run = RunVantage(
      {"match", "-w", ws, "--matcher", "sequential", "--overlap", "2"});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  // The sequence's 7 pairs, then the 3 it chains (1-4, 1-5, 2-5).
  EXPECT_NE(run.out.find("match: 7 / 7 pairs"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("match: track closure: 3 more pairs"),
            std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("10 pairs of 5 images (sequential), 10 matched"),
            std::string::npos)
      << run.out;
  const std::string report = ReadFile(ws + "/report.json");
  EXPECT_NE(report.find("\"selection\": \"sequential\""), std::string::npos)
      << report;
  EXPECT_NE(report.find("\"pairs_tried\": 10"), std::string::npos) << report;
  EXPECT_NE(report.find("\"pairs_from_track_closure\": 3"), std::string::npos)
      << report;
  // --closure-min-tracks 0 turns it off.
  const std::string off = CopyWorkspace("command_off");
  const ChildResult off_run =
      RunVantage({"match", "-w", off, "--matcher", "sequential", "--overlap",
                  "2", "--closure-min-tracks", "0"});
  ASSERT_EQ(off_run.exit_code, 0) << off_run.out;
  EXPECT_NE(off_run.out.find("7 pairs of 5 images (sequential), 7 matched"),
            std::string::npos)
      << off_run.out;
}

}  // namespace
}  // namespace vantage::testing
