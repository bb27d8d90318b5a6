#include "tools/render/scene_render.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "io/ply/camera_frusta.h"
#include "pipeline/base/error.h"
#include "tests/support/temp_dir.h"
#include "tests/tools/render/render_test_util.h"
#include "tools/render/render_view.h"
#include "tools/render/scene_frame.h"

namespace vantage {
namespace {

using testing::IsRed;
using testing::PinholeScene;
using testing::ShareNotBackground;

cv::Vec3b Background(const cv::Mat& picture) {
  return picture.at<cv::Vec3b>(0, 0);  // the margin is always background
}

TEST(SceneRenderTest, FrontViewIsFilledAndShowsEveryFrustum) {
  const Reconstruction r = PinholeScene();
  const PointCloud cloud = CloudFromReconstruction(r);
  RenderOptions options;
  options.width = 800;
  options.height = 600;
  const cv::Mat picture = RenderScene(cloud, &r, options);
  ASSERT_EQ(picture.type(), CV_8UC3);
  ASSERT_EQ(picture.cols, 800);
  ASSERT_EQ(picture.rows, 600);
  const double share = ShareNotBackground(picture, Background(picture));
  std::cout << "synthetic front view: " << 100 * share << " % not background\n";
  // A sparse random volume, its gaps filled as a surface: 34 % measured
  // (10 % as bare splats).
  EXPECT_GT(share, 0.25);

  // Every camera's frustum is drawn where it projects: red pixels near the
  // middle of its apex-to-corner edges.
  const SceneFrame frame = ComputeSceneFrame(cloud, &r);
  const ViewCamera cam = MakeViewCameras(cloud, &r, frame, options)[0];
  const ColouredMesh frusta = CameraFrustaMesh(r, DefaultFrustumSize(r));
  ASSERT_EQ(frusta.vertices.size(), 5 * r.images().size());
  size_t red_found = 0, edges = 0;
  for (size_t f = 0; f < frusta.vertices.size(); f += 5) {
    for (int k = 1; k <= 4; ++k) {
      const Eigen::Vector3d mid = 0.5 * (frusta.vertices[f].cast<double>() +
                                         frusta.vertices[f + k].cast<double>());
      const Eigen::Vector2d px = cam.Project(mid);
      ++edges;
      bool red = false;
      for (int dy = -2; dy <= 2 && !red; ++dy) {
        for (int dx = -2; dx <= 2 && !red; ++dx) {
          const int x = static_cast<int>(px.x()) + dx;
          const int y = static_cast<int>(px.y()) + dy;
          if (x >= 0 && y >= 0 && x < picture.cols && y < picture.rows) {
            red = IsRed(picture.at<cv::Vec3b>(y, x));
          }
        }
      }
      red_found += red;
    }
  }
  EXPECT_EQ(red_found, edges);
}

TEST(SceneRenderTest, WithoutCamerasNoRedIsDrawn) {
  const Reconstruction r = PinholeScene();
  const PointCloud cloud = CloudFromReconstruction(r);
  RenderOptions options;
  options.width = 400;
  options.height = 300;
  options.draw_cameras = false;
  const cv::Mat picture = RenderScene(cloud, &r, options);
  size_t red = 0;
  for (int y = 0; y < picture.rows; ++y) {
    for (int x = 0; x < picture.cols; ++x)
      red += IsRed(picture.at<cv::Vec3b>(y, x));
  }
  EXPECT_EQ(red, 0u);
}

TEST(SceneRenderTest, EveryViewAndEveryOrbitTileShowsTheScene) {
  const Reconstruction r = PinholeScene();
  const PointCloud cloud = CloudFromReconstruction(r);
  for (const char* name : {"top", "front", "side", "orbit"}) {
    SCOPED_TRACE(name);
    RenderOptions options;
    options.view = ParseRenderView(name);
    options.width = 640;
    options.height = 480;
    const cv::Mat picture = RenderScene(cloud, &r, options);
    const cv::Vec3b bg = Background(picture);
    if (options.view != RenderView::kOrbit) {
      EXPECT_GT(ShareNotBackground(picture, bg), 0.05);
      continue;
    }
    for (int k = 0; k < 4; ++k) {
      const cv::Rect tile((k % 2) * 320, (k / 2) * 240, 320, 240);
      EXPECT_GT(ShareNotBackground(picture(tile), bg), 0.05) << "tile " << k;
    }
  }
  EXPECT_THROW(ParseRenderView("bottom"), InputError);
}

// Far stray points must not shrink the scene to a dot.
TEST(SceneRenderTest, FarOutliersDoNotChangeTheFraming) {
  const Reconstruction r = PinholeScene();
  PointCloud cloud = CloudFromReconstruction(r);
  RenderOptions options;
  options.width = 640;
  options.height = 480;
  const cv::Mat clean = RenderScene(cloud, &r, options);
  const size_t n = cloud.xyz.size();
  for (size_t i = 0; i < n / 200; ++i) {  // 0.5 %, a thousand extents away
    cloud.xyz.push_back(Eigen::Vector3f(1e4f * (i % 2 ? 1 : -1), 3e3f, -2e4f));
    cloud.rgb.push_back({255, 255, 255});
  }
  const cv::Mat noisy = RenderScene(cloud, &r, options);
  const double a = ShareNotBackground(clean, Background(clean));
  const double b = ShareNotBackground(noisy, Background(noisy));
  EXPECT_GT(b, 0.9 * a) << a << " " << b;
}

// The up axis follows the cameras: rotating the whole scene rotates it.
TEST(SceneRenderTest, UpAndForwardFollowTheCameras) {
  Reconstruction r = PinholeScene(8, 1000);
  const SceneFrame before = ComputeSceneFrame(CloudFromReconstruction(r), &r);
  EXPECT_TRUE(before.from_cameras);
  const Eigen::Matrix3d q =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  for (auto& [id, image] : r.mutable_images()) {
    image.pose = Pose::FromRotationTranslation(
        image.pose.Rotation() * q.transpose(), image.pose.Translation());
  }
  for (auto& [id, point] : r.mutable_points()) point.xyz = q * point.xyz;
  const SceneFrame after = ComputeSceneFrame(CloudFromReconstruction(r), &r);
  EXPECT_NEAR((after.up - q * before.up).norm(), 0, 1e-6);
  EXPECT_NEAR((after.forward - q * before.forward).norm(), 0, 1e-6);
  EXPECT_NEAR(after.up.dot(after.forward), 0, 1e-9);
}

// A bare slab, wide along x, tall along y, thin along z: the front view
// looks at its face (along z) with y up.
TEST(SceneRenderTest, BareCloudFacesItsThinnestAxis) {
  PointCloud slab;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int i = 0; i < 20000; ++i) {
    slab.xyz.emplace_back(10 * u(rng), 4 * u(rng), 0.3f * u(rng));
  }
  const SceneFrame frame = ComputeSceneFrame(slab, nullptr);
  EXPECT_FALSE(frame.from_cameras);
  EXPECT_GT(std::abs(frame.forward.z()), 0.99);
  EXPECT_GT(std::abs(frame.up.y()), 0.99);
  RenderOptions options;
  options.width = 500;
  options.height = 400;
  const cv::Mat picture = RenderScene(slab, nullptr, options);  // no colours
  EXPECT_GT(ShareNotBackground(picture, Background(picture)), 0.2);  // 26 %
}

TEST(SceneRenderTest, OneMillionPointsRenderInWellUnderASecond) {
  PointCloud cloud;
  std::mt19937 rng(2);
  std::normal_distribution<float> g(0, 1);
  for (int i = 0; i < 1'000'000; ++i) {
    cloud.xyz.emplace_back(3 * g(rng), g(rng), 0.5f * g(rng));
    cloud.rgb.push_back({static_cast<uint8_t>(rng()), 128, 200});
  }
  RenderOptions options;  // 1600 x 1200
  const auto start = std::chrono::steady_clock::now();
  const cv::Mat picture = RenderScene(cloud, nullptr, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::cout << "1M points, 1600x1200 front view: " << seconds << " s\n";
  EXPECT_GT(ShareNotBackground(picture, Background(picture)), 0.2);
  // Not under ASan/UBSan, whose instrumentation is several times slower
  // (1.10 s there on the loaded machine): that build checks memory, not
  // speed; the same rule as the 1M-point PLY read's.
#ifndef __SANITIZE_ADDRESS__  // gcc's -fsanitize=address (tools/test)
  EXPECT_LT(seconds, 1.0);
#endif
}

TEST(SceneRenderTest, PngIsWrittenWholeOrReportsTheFile) {
  const Reconstruction r = PinholeScene(6, 800);
  const testing::ScopedTempDir temp("render");
  const std::filesystem::path& dir = temp.path();
  RenderOptions options;
  options.width = 320;
  options.height = 200;
  const std::string path = (dir / "scene.png").string();
  WriteRenderPng(CloudFromReconstruction(r), &r, options, path);
  const cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  EXPECT_EQ(back.cols, 320);
  EXPECT_EQ(back.rows, 200);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const std::string bad = (dir / "missing" / "scene.png").string();
  try {
    WriteRenderPng(CloudFromReconstruction(r), &r, options, bad);
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {  // a missing output folder: I/O failure
    EXPECT_EQ(std::string(e.what()).rfind(bad, 0), 0u) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vantage
