// Two-view verification: synthetic scenes with known truth (general,
// planar, pure rotation, distorted, uncalibrated, degenerate), determinism,
// and real fountain-P11 pairs against the Strecha ground truth.
#include "features/geometry/two_view_verification.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <thread>

#include "features/matching/matcher.h"
#include "pipeline/base/error.h"
#include "tests/support/fountain_pairs.h"
#include "tests/support/strecha_data.h"
#include "tests/support/synthetic_two_view.h"

namespace vantage {
namespace {

using testing_data::AngleBetweenDeg;
using testing_data::MakeTwoViewScene;
using testing_data::Rotation;
using testing_data::RotationAngleDeg;
using testing_data::SceneShape;
using testing_data::TwoViewScene;
using testing_data::TwoViewSceneOptions;

TwoViewSceneOptions GeneralScene() {
  TwoViewSceneOptions options;
  options.R = Rotation(8, Eigen::Vector3d(0.2, 1, 0.1));
  return options;
}

// Share of the returned inliers that are true inliers, and of the true
// inliers that were returned.
void InlierQuality(const TwoViewScene& scene, const TwoViewGeometry& g,
                   double* precision, double* recall) {
  int correct = 0;
  for (const FeatureMatch& m : g.inlier_matches) {
    correct += scene.is_inlier[m.idx1];
  }
  const int truth =
      std::count(scene.is_inlier.begin(), scene.is_inlier.end(), true);
  *precision =
      g.inlier_matches.empty() ? 0 : double(correct) / g.inlier_matches.size();
  *recall = double(correct) / truth;
}

TwoViewGeometry Verify(const TwoViewScene& scene, bool calibrated,
                       const VerificationOptions& options = {}) {
  const Camera* camera = calibrated ? &scene.camera : nullptr;
  return VerifyPair(scene.keypoints1, scene.keypoints2, scene.matches, camera,
                    camera, options);
}

bool SameGeometry(const TwoViewGeometry& a, const TwoViewGeometry& b) {
  return a.type == b.type && a.inlier_matches == b.inlier_matches &&
         a.E == b.E && a.F == b.F && a.H == b.H && a.R == b.R && a.t == b.t &&
         a.num_inliers_E == b.num_inliers_E &&
         a.num_inliers_H == b.num_inliers_H &&
         a.triangulation_angle_deg == b.triangulation_angle_deg;
}

TEST(VerificationOptionsTest, DefaultsAreValidAndBadValuesAreNamed) {
  EXPECT_EQ(VerificationOptions().Check(), "");
  VerificationOptions options;
  options.min_inliers = 4;
  EXPECT_NE(options.Check().find("min_inliers"), std::string::npos);
  options = {};
  options.max_error_px = 0;
  EXPECT_NE(options.Check().find("max_error_px"), std::string::npos);
  options = {};
  options.confidence = 1;
  EXPECT_NE(options.Check().find("confidence"), std::string::npos);
  options = {};
  options.max_iterations = 0;
  EXPECT_NE(options.Check().find("max_iterations"), std::string::npos);
  options = {};
  options.max_rotation_std_px = 0;
  EXPECT_NE(options.Check().find("max_rotation_std_px"), std::string::npos);
  options = {};
  options.min_parallax_px = -1;
  EXPECT_NE(options.Check().find("min_parallax_px"), std::string::npos);
  options = {};
  options.min_e_f_inlier_ratio = 0;
  EXPECT_NE(options.Check().find("min_e_f_inlier_ratio"), std::string::npos);
  options = VerificationOptions();
  options.max_viewing_angle_deg = 0;
  EXPECT_NE(options.Check().find("max_viewing_angle_deg"), std::string::npos);
  EXPECT_THROW(Verify(MakeTwoViewScene(GeneralScene()), true, options),
               InputError);
}

TEST(VerifyPairTest, RejectsIndicesOutsideTheKeypoints) {
  TwoViewScene scene = MakeTwoViewScene(GeneralScene());
  scene.matches.push_back({0, static_cast<uint32_t>(scene.keypoints2.size())});
  EXPECT_THROW(Verify(scene, true), std::invalid_argument);
}

TEST(VerifyPairTest, EssentialMatrixRecoversTheRelativePose) {
  const TwoViewScene scene = MakeTwoViewScene(GeneralScene());
  const TwoViewGeometry g = Verify(scene, true);
  ASSERT_EQ(g.type, TwoViewGeometryType::kCalibrated) << ToString(g.type);
  ASSERT_TRUE(g.has_relative_pose);
  EXPECT_LT(RotationAngleDeg(g.R.transpose() * scene.R), 0.1);
  EXPECT_LT(AngleBetweenDeg(g.t, scene.t), 1.0);
  EXPECT_NEAR(g.t.norm(), 1.0, 1e-9);
  double precision, recall;
  InlierQuality(scene, g, &precision, &recall);
  EXPECT_GT(precision, 0.97);
  EXPECT_GT(recall, 0.95);
  EXPECT_EQ(g.num_inliers_E, static_cast<int>(g.inlier_matches.size()));
  // E agrees with the pose it was decomposed into, up to scale and sign.
  Eigen::Matrix3d tx;
  tx << 0, -g.t.z(), g.t.y(), g.t.z(), 0, -g.t.x(), -g.t.y(), g.t.x(), 0;
  const Eigen::Matrix3d e = tx * g.R;
  const double s = (g.E.array() * e.array()).sum() > 0 ? 1 : -1;
  EXPECT_LT((g.E / g.E.norm() - s * e / e.norm()).norm(), 1e-6);
  // The median triangulation angle of this scene is a few degrees.
  EXPECT_GT(g.triangulation_angle_deg, 2);
  EXPECT_LT(g.triangulation_angle_deg, 15);
  std::printf(
      "E: R err %.4f deg, t err %.3f deg, %d inliers, precision %.3f, "
      "recall %.3f\n",
      RotationAngleDeg(g.R.transpose() * scene.R),
      AngleBetweenDeg(g.t, scene.t), g.num_inliers_E, precision, recall);
}

// The rotation's standard deviation follows the data: more noise or fewer
// points, a larger value; and it predicts the actual error (over several
// scenes, errors beyond 4 sigma do not occur).
TEST(VerifyPairTest, RotationUncertaintyFollowsNoiseAndPointCount) {
  auto run = [](double noise_px, int points, uint32_t seed) {
    TwoViewSceneOptions options = GeneralScene();
    options.noise_px = noise_px;
    options.num_points = points;
    options.outlier_fraction = 0.1;
    options.seed = seed;
    const TwoViewScene scene = MakeTwoViewScene(options);
    VerificationOptions loose;
    loose.max_rotation_std_px = 1e9;  // report, do not flag
    return std::make_pair(scene, Verify(scene, true, loose));
  };
  const auto [base_scene, base] = run(0.5, 400, 1);
  const auto [noisy_scene, noisy] = run(2.0, 400, 1);
  const auto [few_scene, few] = run(0.5, 40, 1);
  ASSERT_TRUE(base.has_relative_pose && noisy.has_relative_pose &&
              few.has_relative_pose);
  EXPECT_GT(base.rotation_std_deg, 0);
  EXPECT_GT(noisy.rotation_std_deg, 2.5 * base.rotation_std_deg);
  EXPECT_GT(few.rotation_std_deg, 2 * base.rotation_std_deg);
  std::vector<double> ratios;
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    const auto [scene, g] = run(1.0, 100, seed);
    ASSERT_TRUE(g.has_relative_pose) << "seed " << seed;
    ratios.push_back(RotationAngleDeg(g.R.transpose() * scene.R) /
                     g.rotation_std_deg);
  }
  std::sort(ratios.begin(), ratios.end());
  std::printf("rotation error / std over 20 scenes: median %.2f max %.2f\n",
              ratios[10], ratios.back());
  // |error| of a 3-D Gaussian rotation error is ~1.6 sigma on average (the
  // std is the largest axis', so a little less): the std is the right size.
  // The tail is heavier (outliers inside the threshold), but bounded.
  EXPECT_GT(ratios[10], 0.5);
  EXPECT_LT(ratios[10], 2.5);
  EXPECT_LT(ratios.back(), 10.0);
  // With enough noise the default threshold flags the pair: kept, with its
  // matches, but with no relative pose on offer.
  TwoViewSceneOptions options = GeneralScene();
  options.noise_px = 3.0;
  options.num_points = 30;
  options.outlier_fraction = 0;
  const TwoViewGeometry flagged = Verify(MakeTwoViewScene(options), true);
  EXPECT_EQ(flagged.type, TwoViewGeometryType::kCalibrated);
  EXPECT_TRUE(flagged.risks & kRiskUncertainPose) << RiskNames(flagged.risks);
  EXPECT_FALSE(flagged.has_relative_pose);
  EXPECT_FALSE(flagged.inlier_matches.empty());
  EXPECT_GT(flagged.rotation_std_px, VerificationOptions().max_rotation_std_px);
  EXPECT_NEAR(flagged.rotation_std_px,
              flagged.rotation_std_deg * M_PI / 180 * 1500, 1e-9);
}

// Camera 2 on a circle around the middle of the point volume, looking at
// it from `degrees` away from camera 1's viewing direction.
TwoViewSceneOptions SceneSeenFrom(double degrees) {
  TwoViewSceneOptions options;
  const double a = degrees * M_PI / 180.0;
  options.R = Rotation(degrees, Eigen::Vector3d(0, 1, 0));
  options.center2 = Eigen::Vector3d(9 * std::sin(a), 0.1, 9 - 9 * std::cos(a));
  return options;
}

TEST(VerifyPairTest, ViewsTooFarApartAreKeptButFlagged) {
  const TwoViewGeometry wide =
      Verify(MakeTwoViewScene(SceneSeenFrom(60)), true);
  EXPECT_EQ(wide.type, TwoViewGeometryType::kCalibrated) << ToString(wide.type);
  EXPECT_TRUE(wide.has_relative_pose);
  EXPECT_LT(RotationAngleDeg(wide.R.transpose() *
                             Rotation(60, Eigen::Vector3d(0, 1, 0))),
            0.1);

  EXPECT_EQ(wide.risks, kRiskNone);

  const TwoViewGeometry too_wide =
      Verify(MakeTwoViewScene(SceneSeenFrom(80)), true);
  EXPECT_EQ(too_wide.type, TwoViewGeometryType::kCalibrated)
      << ToString(too_wide.type);
  EXPECT_EQ(too_wide.risks, kRiskWideViewpoint) << RiskNames(too_wide.risks);
  EXPECT_FALSE(too_wide.has_relative_pose);         // not offered as a pose
  EXPECT_GT(too_wide.inlier_matches.size(), 200u);  // but its matches stay

  VerificationOptions accept_all;
  accept_all.max_viewing_angle_deg = 180;
  const TwoViewGeometry allowed =
      Verify(MakeTwoViewScene(SceneSeenFrom(80)), true, accept_all);
  EXPECT_EQ(allowed.type, TwoViewGeometryType::kCalibrated);
  EXPECT_EQ(allowed.risks, kRiskNone);
  EXPECT_TRUE(allowed.has_relative_pose);
}

// Every gate is in pixels, counts or angles of the geometry: the same
// scene at 640 and 3072 px wide (the same 3D points and poses, the focal
// length scaled with the width, the same pixel noise) gets the same
// verdict: type, risks, rejection, and nearly the same inliers.
TEST(VerifyPairTest, SameSceneSameVerdictAtTwoResolutions) {
  struct Case {
    const char* name;
    TwoViewSceneOptions options;
  };
  std::vector<Case> cases;
  cases.push_back({"general", GeneralScene()});
  cases.push_back({"80 deg apart", SceneSeenFrom(80)});
  TwoViewSceneOptions noisy = GeneralScene();
  noisy.noise_px = 3.0;
  noisy.num_points = 30;
  noisy.outlier_fraction = 0;
  cases.push_back({"noisy and few", noisy});
  TwoViewSceneOptions plane = GeneralScene();
  plane.shape = SceneShape::kPlane;
  cases.push_back({"plane", plane});
  TwoViewSceneOptions rotation = GeneralScene();
  rotation.center2 = Eigen::Vector3d::Zero();
  cases.push_back({"pure rotation", rotation});
  TwoViewSceneOptions random = GeneralScene();
  random.outlier_fraction = 1.0;
  random.num_points = 300;
  cases.push_back({"random matches", random});
  TwoViewSceneOptions distorted = GeneralScene();
  distorted.radial_k = -0.15;
  cases.push_back({"distorted", distorted});
  for (Case c : cases) {
    for (bool calibrated : {true, false}) {
      TwoViewGeometry g[2];
      const int widths[2] = {640, 3072};
      for (int k = 0; k < 2; ++k) {
        c.options.width = widths[k];
        g[k] = Verify(MakeTwoViewScene(c.options), calibrated);
      }
      SCOPED_TRACE(std::string(c.name) +
                   (calibrated ? ", calibrated" : ", uncalibrated"));
      EXPECT_EQ(g[0].type, g[1].type)
          << ToString(g[0].type) << " vs " << ToString(g[1].type);
      EXPECT_EQ(g[0].risks, g[1].risks)
          << RiskNames(g[0].risks) << " vs " << RiskNames(g[1].risks);
      EXPECT_EQ(g[0].rejection, g[1].rejection);
      const double n0 = g[0].inlier_matches.size();
      const double n1 = g[1].inlier_matches.size();
      EXPECT_LE(std::abs(n0 - n1), 0.03 * std::max(n0, n1) + 1)
          << n0 << " vs " << n1;
      if (g[0].type == TwoViewGeometryType::kCalibrated) {
        // The same pixels of uncertainty, 4.8 times fewer degrees.
        EXPECT_NEAR(g[0].rotation_std_px, g[1].rotation_std_px,
                    0.2 * g[1].rotation_std_px);
      }
      std::printf("%-16s %-12s %s, %s, %zu / %zu inliers, std %.2f / %.2f px\n",
                  c.name, calibrated ? "calibrated" : "uncalibrated",
                  ToString(g[0].type), RiskNames(g[0].risks).c_str(),
                  g[0].inlier_matches.size(), g[1].inlier_matches.size(),
                  g[0].rotation_std_px, g[1].rotation_std_px);
    }
  }
}

// An EXIF prior is checked against the data: a focal length half the true
// one makes E explain markedly fewer matches than F, and the pair is
// verified with F and flagged; the right focal length passes. (Errors of
// a third or less still fit E on this scene: the focal-length check after
// matching catches those.)
TEST(VerifyPairTest, AWrongIntrinsicsPriorIsCaughtByTheFundamentalMatrix) {
  const TwoViewScene scene = MakeTwoViewScene(GeneralScene());
  const TwoViewGeometry right = VerifyPair(
      scene.keypoints1, scene.keypoints2, scene.matches, &scene.camera,
      &scene.camera, VerificationOptions(), CalibrationTrust::kPrior);
  EXPECT_EQ(right.type, TwoViewGeometryType::kCalibrated);
  EXPECT_EQ(right.risks, kRiskNone) << RiskNames(right.risks);
  EXPECT_GT(right.num_inliers_F, 0);  // F was fitted to check the prior
  Camera wrong = scene.camera;        // half the focal length, as a wrong crop
  wrong.params[0] *= 0.5;             // factor in the EXIF would give
  wrong.params[1] *= 0.5;
  const TwoViewGeometry caught =
      VerifyPair(scene.keypoints1, scene.keypoints2, scene.matches, &wrong,
                 &wrong, VerificationOptions(), CalibrationTrust::kPrior);
  EXPECT_EQ(caught.type, TwoViewGeometryType::kUncalibrated)
      << ToString(caught.type);
  EXPECT_TRUE(caught.risks & kRiskCalibrationMismatch);
  EXPECT_FALSE(caught.has_relative_pose);
  EXPECT_EQ(caught.inlier_matches.size(),
            static_cast<size_t>(caught.num_inliers_F));
  // A given calibration is not second-guessed: E only.
  const TwoViewGeometry given =
      VerifyPair(scene.keypoints1, scene.keypoints2, scene.matches, &wrong,
                 &wrong, VerificationOptions(), CalibrationTrust::kGiven);
  EXPECT_EQ(given.num_inliers_F, 0);
  EXPECT_EQ(given.risks & kRiskCalibrationMismatch, 0u);
}

TEST(VerifyPairTest, AccurateMethodAlsoRecoversThePose) {
  const TwoViewScene scene = MakeTwoViewScene(GeneralScene());
  VerificationOptions options;
  options.method = RobustMethod::kAccurate;
  const TwoViewGeometry g = Verify(scene, true, options);
  ASSERT_EQ(g.type, TwoViewGeometryType::kCalibrated) << ToString(g.type);
  EXPECT_LT(RotationAngleDeg(g.R.transpose() * scene.R), 0.1);
  EXPECT_LT(AngleBetweenDeg(g.t, scene.t), 1.0);
}

TEST(VerifyPairTest, NormalisationUndoesRadialDistortion) {
  TwoViewSceneOptions options = GeneralScene();
  options.radial_k = -0.15;  // strong barrel distortion at the corners
  const TwoViewScene scene = MakeTwoViewScene(options);
  const TwoViewGeometry g = Verify(scene, true);
  ASSERT_EQ(g.type, TwoViewGeometryType::kCalibrated) << ToString(g.type);
  EXPECT_LT(RotationAngleDeg(g.R.transpose() * scene.R), 0.1);
  double precision, recall;
  InlierQuality(scene, g, &precision, &recall);
  EXPECT_GT(recall, 0.95);
}

TEST(VerifyPairTest, WithoutIntrinsicsTheFundamentalMatrixIsUsed) {
  const TwoViewScene scene = MakeTwoViewScene(GeneralScene());
  const TwoViewGeometry g = Verify(scene, false);
  ASSERT_EQ(g.type, TwoViewGeometryType::kUncalibrated) << ToString(g.type);
  EXPECT_FALSE(g.has_relative_pose);
  EXPECT_EQ(g.num_inliers_E, 0);
  EXPECT_EQ(g.num_inliers_F, static_cast<int>(g.inlier_matches.size()));
  double precision, recall;
  InlierQuality(scene, g, &precision, &recall);
  EXPECT_GT(precision, 0.97);
  EXPECT_GT(recall, 0.95);
  // F is K^-T E K^-1 of the true pose, up to scale and sign.
  const std::vector<double>& p = scene.camera.params;
  Eigen::Matrix3d k;
  k << p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1;
  Eigen::Matrix3d tx;
  tx << 0, -scene.t.z(), scene.t.y(), scene.t.z(), 0, -scene.t.x(),
      -scene.t.y(), scene.t.x(), 0;
  const Eigen::Matrix3d f =
      k.inverse().transpose() * tx * scene.R * k.inverse();
  const double s = (g.F.array() * f.array()).sum() > 0 ? 1 : -1;
  EXPECT_LT((g.F / g.F.norm() - s * f / f.norm()).norm(), 0.02);
}

TEST(VerifyPairTest, APlanarSceneIsPlanar) {
  TwoViewSceneOptions options = GeneralScene();
  options.shape = SceneShape::kPlane;
  const TwoViewScene scene = MakeTwoViewScene(options);
  const TwoViewGeometry g = Verify(scene, true);
  EXPECT_EQ(g.type, TwoViewGeometryType::kPlanar) << ToString(g.type);
  EXPECT_GE(g.num_inliers_H, 0.8 * g.num_inliers_E);
  EXPECT_GT(g.triangulation_angle_deg, 1.0);
  double precision, recall;
  InlierQuality(scene, g, &precision, &recall);
  EXPECT_GT(precision, 0.97);
  EXPECT_GT(recall, 0.95);
  // Without intrinsics the plane is still recognised.
  EXPECT_EQ(Verify(scene, false).type, TwoViewGeometryType::kPlanar);
}

TEST(VerifyPairTest, APureRotationIsPanoramic) {
  TwoViewSceneOptions options = GeneralScene();
  options.center2 = Eigen::Vector3d::Zero();
  const TwoViewScene scene = MakeTwoViewScene(options);
  const TwoViewGeometry g = Verify(scene, true);
  EXPECT_EQ(g.type, TwoViewGeometryType::kPanoramic) << ToString(g.type);
  EXPECT_LT(g.triangulation_angle_deg, 1.0);
  double precision, recall;
  InlierQuality(scene, g, &precision, &recall);
  EXPECT_GT(precision, 0.97);
  EXPECT_GT(recall, 0.95);
  // The homography of a pure rotation is R itself (normalised frame).
  const Eigen::Matrix3d h = g.H / std::cbrt(g.H.determinant());
  EXPECT_LT((h - scene.R).norm(), 1e-3);
}

TEST(VerifyPairTest, TooFewOrRandomMatchesAreDegenerate) {
  TwoViewScene scene = MakeTwoViewScene(GeneralScene());
  scene.matches.resize(VerificationOptions().min_inliers - 1);
  TwoViewGeometry g = Verify(scene, true);
  EXPECT_EQ(g.type, TwoViewGeometryType::kDegenerate);
  EXPECT_TRUE(g.inlier_matches.empty());
  EXPECT_FALSE(g.has_relative_pose);
  EXPECT_EQ(g.rejection, PairRejection::kTooFewMatches);

  TwoViewSceneOptions options = GeneralScene();
  options.outlier_fraction = 1.0;
  options.num_points = 300;
  scene = MakeTwoViewScene(options);
  g = Verify(scene, true);
  EXPECT_EQ(g.type, TwoViewGeometryType::kDegenerate)
      << ToString(g.type) << " E " << g.num_inliers_E << " H "
      << g.num_inliers_H;
  EXPECT_TRUE(g.inlier_matches.empty());
  EXPECT_FALSE(g.has_relative_pose);
  EXPECT_EQ(g.rejection, PairRejection::kTooFewInliers);
  // F has two more degrees of freedom than E and no cheirality test: on
  // 300 random matches its best 4 px band catches ~15 by chance (16 with
  // this seed, just above min_inliers), so only bound it loosely here.
  g = Verify(scene, false);
  EXPECT_LT(g.num_inliers_F, 0.1 * scene.matches.size());
  // ... and the a-contrario test sees them for what they are.
  EXPECT_EQ(g.type, TwoViewGeometryType::kDegenerate);
  EXPECT_EQ(g.rejection, PairRejection::kChanceInliers);
  std::printf("random matches without intrinsics: %s, F %d, H %d\n",
              ToString(g.type), g.num_inliers_F, g.num_inliers_H);
}

TEST(VerifyPairTest, SameSeedSameResultAcrossRunsAndThreads) {
  TwoViewSceneOptions options = GeneralScene();
  options.outlier_fraction = 0.5;
  const TwoViewScene scene = MakeTwoViewScene(options);
  for (RobustMethod method : {RobustMethod::kMagsac, RobustMethod::kAccurate}) {
    for (bool calibrated : {true, false}) {
      VerificationOptions v;
      v.method = method;
      v.seed = 42;
      const TwoViewGeometry first = Verify(scene, calibrated, v);
      ASSERT_NE(first.type, TwoViewGeometryType::kDegenerate);
      EXPECT_TRUE(SameGeometry(first, Verify(scene, calibrated, v)));
      TwoViewGeometry in_thread[2];
      std::thread a([&] { in_thread[0] = Verify(scene, calibrated, v); });
      std::thread b([&] { in_thread[1] = Verify(scene, calibrated, v); });
      a.join();
      b.join();
      EXPECT_TRUE(SameGeometry(first, in_thread[0]));
      EXPECT_TRUE(SameGeometry(first, in_thread[1]));
      // OpenCV's own thread count and global RNG must not matter either.
      const int cv_threads = cv::getNumThreads();
      cv::setNumThreads(1);
      cv::setRNGSeed(12345);
      EXPECT_TRUE(SameGeometry(first, Verify(scene, calibrated, v)));
      cv::setNumThreads(cv_threads);
    }
  }
}

// ---- real data: fountain-P11 against the Strecha ground truth ----------

std::vector<const ImageFeatures*> Features(const std::string& set,
                                           const std::vector<int>& images) {
  return testing_data::StrechaFeatures(set, images,
                                       testing_data::kTestImageSize,
                                       testing_data::kTestMaxFeatures);
}

TEST(FountainVerificationTest, RelativePosesAgreeWithGroundTruth) {
  if (!testing_data::HaveStrecha("fountain-P11")) {
    GTEST_SKIP() << "fountain-P11 not found under " VANTAGE_SHARED_DATASETS;
  }
  testing_data::CheckFountainPairs(testing_data::kTestImageSize,
                                   testing_data::kTestMaxFeatures);
}

TEST(FountainVerificationTest, AnUnrelatedSceneIsRejected) {
  if (!testing_data::HaveStrecha("fountain-P11") ||
      !testing_data::HaveStrecha("Herz-Jesus-P8")) {
    GTEST_SKIP() << "Strecha sets not found under " VANTAGE_SHARED_DATASETS;
  }
  const ImageFeatures& fountain = *Features("fountain-P11", {0})[0];
  const ImageFeatures& herz = *Features("Herz-Jesus-P8", {0})[0];
  const auto matches =
      MatchDescriptors(*PrepareDescriptors(fountain.descriptors),
                       *PrepareDescriptors(herz.descriptors), MatchOptions());
  const Camera camera = testing_data::StrechaCamera("fountain-P11");
  const TwoViewGeometry g =
      VerifyPair(fountain.keypoints, herz.keypoints, matches, &camera, &camera,
                 VerificationOptions());
  std::printf("fountain 0000 vs Herz-Jesus 0000: %zu matches, %s, E %d, H %d\n",
              matches.size(), ToString(g.type), g.num_inliers_E,
              g.num_inliers_H);
  EXPECT_EQ(g.type, TwoViewGeometryType::kDegenerate);
  EXPECT_FALSE(g.has_relative_pose);
  EXPECT_TRUE(g.inlier_matches.empty());
}

TEST(FountainVerificationTest, SameSeedSameInliersAcrossRunsAndThreads) {
  if (!testing_data::HaveStrecha("fountain-P11")) {
    GTEST_SKIP() << "fountain-P11 not found under " VANTAGE_SHARED_DATASETS;
  }
  const auto features = Features("fountain-P11", {3, 5});
  const auto matches = MatchDescriptors(
      *PrepareDescriptors(features[0]->descriptors),
      *PrepareDescriptors(features[1]->descriptors), MatchOptions());
  const Camera camera = testing_data::StrechaCamera("fountain-P11");
  for (RobustMethod method : {RobustMethod::kMagsac, RobustMethod::kAccurate}) {
    VerificationOptions options;
    options.method = method;
    options.seed = 7;
    auto run = [&] {
      return VerifyPair(features[0]->keypoints, features[1]->keypoints, matches,
                        &camera, &camera, options);
    };
    const TwoViewGeometry first = run();
    ASSERT_EQ(first.type, TwoViewGeometryType::kCalibrated);
    EXPECT_TRUE(SameGeometry(first, run()));
    TwoViewGeometry in_thread[2];
    std::thread a([&] { in_thread[0] = run(); });
    std::thread b([&] { in_thread[1] = run(); });
    a.join();
    b.join();
    EXPECT_TRUE(SameGeometry(first, in_thread[0]));
    EXPECT_TRUE(SameGeometry(first, in_thread[1]));
  }
}

}  // namespace
}  // namespace vantage
