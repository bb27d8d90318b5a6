// --masks on a synthetic room with a textured card that moves on its own
// between frames (a passer-by): masked out, none of its features is kept
// and the poses come out closer to the truth than with the card's features
// in; at two resolutions, one of them downscaled for extraction so that the
// mask is too. Plus the mask reader and the workspace's memory of masks.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "datasets/evaluation.h"
#include "io/images/image_mask.h"
#include "io/models/colmap_model.h"
#include "io/workspace/workspace_database.h"
#include "pipeline/base/error.h"
#include "pipeline/stages/feature_stage.h"
#include "pipeline/stages/reconstruct_stage.h"
#include "tests/support/synthetic_video.h"
#include "tests/support/temp_dir.h"

namespace vantage::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 6;

// The card in frame k: 2 x 2 units, 5 units in front of the first camera,
// following the camera sideways at half its speed while it slides down a
// little each frame (so its features fit no rigid scene, yet shift only a
// few pixels between neighbouring frames: a pair's RANSAC takes them in).
MovingCard CardInFrame(int k, double s, const cv::Mat& texture) {
  MovingCard card;
  card.origin = Eigen::Vector3d(0.5 * 3 * s - 1, -1.2 + 0.04 * k, -2);
  card.u = Eigen::Vector3d(2, 0, 0);
  card.v = Eigen::Vector3d(0, 2, 0);
  card.texture = texture;
  return card;
}

struct Scene {
  std::string images, masks;
  std::map<std::string, GroundTruthPose> truth;
  std::map<std::string, cv::Mat> ignored;  // 255 where the mask is zero
  std::string intrinsics;
};

// The frames as PNGs and their masks: the card's pixels widened by 1% of
// the image width (its blurred edge and the DoG support around it).
Scene WriteScene(const std::string& dir, int width) {
  const int height = width * 3 / 4;
  Scene scene{dir + "/images", dir + "/masks", {}, {}, ""};
  fs::create_directories(scene.images);
  fs::create_directories(scene.masks);
  const SyntheticRoom room;
  const cv::Mat texture = MakeTexture(400, 400, 21);
  const std::vector<double> path = LinearPath(kFrames, -0.8, 0.8);
  const int margin = std::max(2, width / 100);
  const cv::Mat widen = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(2 * margin + 1, 2 * margin + 1));
  for (int k = 0; k < kFrames; ++k) {
    const MovingCard card = CardInFrame(k, path[k], texture);
    cv::Mat card_pixels;
    const cv::Mat frame =
        room.Render(path[k], width, height, &card, &card_pixels);
    const std::string name = "frame_" + std::to_string(k) + ".png";
    cv::imwrite(scene.images + "/" + name, frame);
    cv::Mat ignored;
    cv::dilate(card_pixels, ignored, widen);
    cv::imwrite(MaskPathFor(scene.masks, name), 255 - ignored);
    scene.ignored[name] = ignored;
    GroundTruthPose pose;
    SyntheticRoom::CameraAt(path[k], &pose.world_to_camera, &pose.center);
    scene.truth[name] = pose;
  }
  const double f = std::hypot(width, height);
  std::ostringstream k;
  k.precision(17);
  k << f << "," << f << "," << width / 2.0 << "," << height / 2.0;
  scene.intrinsics = k.str();
  return scene;
}

struct Result {
  PoseEvaluation poses;
  size_t registered = 0;
  int features_on_card = 0;  // keypoints on pixels the mask ignores
  int features = 0;
};

Result Reconstruct(const Scene& scene, const std::string& out,
                   const std::string& mask_dir, int max_image_size) {
  ReconstructOptions o;
  o.image_dir = scene.images;
  o.output_dir = out;
  o.features.mask_dir = mask_dir;
  o.features.sift.max_image_size = max_image_size;
  std::array<double, 4> k{};
  std::istringstream in(scene.intrinsics);
  for (double& v : k) {
    in >> v;
    in.ignore(1);
  }
  o.features.camera.intrinsics = k;
  o.features.camera.model = CameraModelId::kPinhole;
  o.features.num_threads = 2;
  o.matching.num_threads = 2;
  o.progress = ProgressMode::kQuiet;
  std::ostringstream log;
  const ReconstructSummary summary = RunReconstruction(o, log);
  Result result;
  result.registered = summary.registered;
  const Reconstruction model = ReadColmapText(out + "/sparse");
  const auto poses = EvaluatePoses(RegisteredPosesByName(model), scene.truth);
  EXPECT_TRUE(poses.has_value());
  if (poses) result.poses = *poses;
  WorkspaceDatabase db(out + ".workspace",
                       WorkspaceDatabase::OpenMode::kExisting);
  for (const WorkspaceImage& image : db.ReadImages()) {
    const cv::Mat& ignored = scene.ignored.at(image.name);
    for (const Keypoint& kp : db.ReadKeypoints(image.image_id)) {
      ++result.features;
      const int col = std::clamp(static_cast<int>(kp.x), 0, ignored.cols - 1);
      const int row = std::clamp(static_cast<int>(kp.y), 0, ignored.rows - 1);
      if (ignored.at<uint8_t>(row, col)) ++result.features_on_card;
    }
  }
  return result;
}

class MovingCardScene : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(MovingCardScene, MaskedCardLeavesNoFeaturesAndBetterPoses) {
  const auto [width, max_image_size] = GetParam();
  ScopedTempDir dir("masks");
  const Scene scene = WriteScene(dir.path().string(), width);
  const Result plain =
      Reconstruct(scene, dir.path().string() + "/plain", "", max_image_size);
  const Result masked = Reconstruct(scene, dir.path().string() + "/masked",
                                    scene.masks, max_image_size);
  std::cout << width << " px (extracted at " << max_image_size
            << "): without masks " << plain.features_on_card << " of "
            << plain.features << " features on the card, " << plain.registered
            << " registered, median / max position error "
            << plain.poses.median_position << " / " << plain.poses.max_position
            << ", rotation " << plain.poses.median_rotation_deg << " / "
            << plain.poses.max_rotation_deg << " deg; with masks "
            << masked.features_on_card << " of " << masked.features << ", "
            << masked.registered << " registered, "
            << masked.poses.median_position << " / "
            << masked.poses.max_position << ", "
            << masked.poses.median_rotation_deg << " / "
            << masked.poses.max_rotation_deg << " deg\n";
  // The card is a large share of what is seen without the mask...
  EXPECT_GT(plain.features_on_card, plain.features / 5);
  // ... and none of it is left with the mask.
  EXPECT_EQ(masked.features_on_card, 0);
  EXPECT_EQ(masked.registered, static_cast<size_t>(kFrames));
  // The card's features pull the poses off (by ~5 degrees here); without
  // them the poses are exact to noise. A factor of 5 leaves room for both.
  EXPECT_LT(5 * masked.poses.max_position, plain.poses.max_position);
  EXPECT_LT(5 * masked.poses.median_position, plain.poses.median_position);
  EXPECT_LT(5 * masked.poses.max_rotation_deg, plain.poses.max_rotation_deg);
}

// 640 px extracted at full size; 960 px extracted at 600 px, so the mask
// is downscaled (nearest neighbour) with the image.
INSTANTIATE_TEST_SUITE_P(TwoResolutions, MovingCardScene,
                         ::testing::Values(std::make_pair(640, 3200),
                                           std::make_pair(960, 600)));

// Zero is ignored and anything else kept, whatever the mask's depth: a
// 16-bit 1 is not rounded to 0, a colour pixel counts by its grey value.
TEST(ImageMask, ZeroIsIgnoredAtAnyDepth) {
  cv::Mat deep(4, 6, CV_16U, cv::Scalar(0));
  deep.colRange(3, 6).setTo(1);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(cv::imencode(".png", deep, bytes));
  const cv::Mat keep = DecodeImageMask("m.png", bytes, 6, 4, "i.png");
  EXPECT_EQ(cv::countNonZero(keep.colRange(0, 3)), 0);
  EXPECT_EQ(cv::countNonZero(keep.colRange(3, 6)), 12);
  EXPECT_DOUBLE_EQ(MaskedShare(keep), 0.5);

  cv::Mat colour(4, 6, CV_8UC3, cv::Scalar(0, 0, 0));
  colour.at<cv::Vec3b>(0, 0) = cv::Vec3b(200, 10, 10);
  ASSERT_TRUE(cv::imencode(".png", colour, bytes));
  EXPECT_EQ(cv::countNonZero(DecodeImageMask("m.png", bytes, 6, 4, "i.png")),
            1);
  try {
    DecodeImageMask("m.png", bytes, 7, 4, "i.png");
    ADD_FAILURE() << "a 6x4 mask taken for a 7x4 image";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "m.png: the mask is 6x4 px but its image i.png is 7x4 px");
  }
  EXPECT_EQ(MaskPathFor("masks", "shoot2/IMG_1.JPG"),
            "masks/shoot2/IMG_1.JPG.png");
}

}  // namespace
}  // namespace vantage::testing
