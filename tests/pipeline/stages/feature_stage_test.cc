// `vantage features` on real (downscaled) fountain images, run as a child
// process: resuming after SIGKILL, bad images, refused workspaces.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <sqlite3.h>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <thread>

#include "io/workspace/workspace_database.h"
#include "tests/pipeline/stages/pipeline_test_util.h"

namespace vantage::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kSide = 800;

#define REQUIRE_FOUNTAIN(dir, count)                                           \
  if (!WriteSmallFountain(dir, count, kSide)) {                                \
    GTEST_SKIP() << "fountain-P11 not found under " << VANTAGE_SHARED_DATASETS \
                 << "/strecha; skipping";                                      \
  }

// name -> (image_id, extracted_at) straight from the images table.
std::map<std::string, std::pair<int, double>> ImageRows(
    const std::string& database) {
  std::map<std::string, std::pair<int, double>> rows;
  sqlite3* db = nullptr;
  sqlite3_open_v2(database.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db, "SELECT name, image_id, extracted_at FROM images", -1,
                     &stmt, nullptr);
  while (sqlite3_step(stmt) == SQLITE_ROW) {
    rows[reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0))] = {
        sqlite3_column_int(stmt, 1), sqlite3_column_double(stmt, 2)};
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return rows;
}

TEST(FeaturesCommand, KilledRunResumesWithoutRedoingFinishedImages) {
  TempDir dir;
  const std::string images = dir.Sub("images");
  constexpr int kImages = 6;
  REQUIRE_FOUNTAIN(images, kImages);
  const std::string ws = dir.Sub("ws");
  const std::string database = ws + "/database.db";
  const std::vector<std::string> args = {"features", images,      "-w",
                                         ws,         "--threads", "1"};

  const int pid = StartVantage(args, dir.Sub("killed.log"));
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int committed = 0;
  while (committed < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    committed = CountRows(database, "images");
  }
  kill(pid, SIGKILL);
  EXPECT_EQ(WaitChild(pid), -1) << "the first run ended before the kill";
  const std::map<std::string, std::pair<int, double>> before =
      ImageRows(database);
  ASSERT_GE(before.size(), 1u) << ReadFile(dir.Sub("killed.log"));
  ASSERT_LT(before.size(), static_cast<size_t>(kImages))
      << "every image was committed before the kill: nothing to resume";

  const ChildResult resumed = RunVantage(args);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("skipped " + std::to_string(before.size()) +
                             " already extracted"),
            std::string::npos)
      << resumed.out;
  const std::map<std::string, std::pair<int, double>> after =
      ImageRows(database);
  EXPECT_EQ(after.size(), static_cast<size_t>(kImages));
  for (const auto& [name, row] : before) {
    ASSERT_TRUE(after.count(name)) << name;
    EXPECT_EQ(after.at(name), row) << name << " was extracted again";
  }

  // The interrupted-and-resumed workspace equals an uninterrupted one.
  const std::string clean = dir.Sub("clean");
  const ChildResult fresh = RunVantage(
      {"features", images, "-w", clean, "--threads", "2", "--quiet"});
  ASSERT_EQ(fresh.exit_code, 0) << fresh.out;
  EXPECT_TRUE(fresh.out.empty()) << "--quiet printed:\n" << fresh.out;
  EXPECT_EQ(FirstDifference(DumpWorkspace(ws), DumpWorkspace(clean)), "");

  // A third run has nothing left to do.
  const ChildResult again = RunVantage(args);
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find("skipped 6 already extracted; 0 to extract"),
            std::string::npos)
      << again.out;
}

TEST(FeaturesCommand, BadImagesAreNamedAndTheGoodOnesExtracted) {
  TempDir dir;
  const std::string images = dir.Sub("images");
  REQUIRE_FOUNTAIN(images, 2);
  {
    // A JPEG cut off after a third of its bytes.
    const std::string good = ReadFile(images + "/0000.jpg");
    std::ofstream(images + "/cut.jpg", std::ios::binary)
        << good.substr(0, good.size() / 3);
  }
  std::ofstream(images + "/empty.jpg").close();
  std::ofstream(images + "/notes.png") << "not an image at all\n";
  const std::string ws = dir.Sub("ws");

  const ChildResult run = RunVantage({"features", images, "-w", ws});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  for (const char* bad : {"cut.jpg", "empty.jpg", "notes.png"}) {
    EXPECT_NE(run.out.find(std::string("bad image ") + bad), std::string::npos)
        << bad << " not reported in:\n"
        << run.out;
  }
  {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
    const std::vector<WorkspaceImage> stored = db.ReadImages();
    ASSERT_EQ(stored.size(), 2u);
    EXPECT_EQ(stored[0].name, "0000.jpg");
    EXPECT_EQ(stored[1].name, "0001.jpg");
    EXPECT_GT(stored[0].num_keypoints, 500);
    EXPECT_EQ(db.ReadFailedImages().size(), 3u);
  }

  // Unchanged bad images are reported again without a retry; a replaced one
  // is retried and extracted.
  fs::copy_file(images + "/0000.jpg", images + "/empty.jpg",
                fs::copy_options::overwrite_existing);
  const ChildResult resumed = RunVantage({"features", images, "-w", ws});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("bad image cut.jpg"), std::string::npos)
      << resumed.out;
  EXPECT_NE(resumed.out.find("not retried"), std::string::npos) << resumed.out;
  EXPECT_EQ(resumed.out.find("bad image empty.jpg"), std::string::npos)
      << resumed.out;
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  EXPECT_EQ(db.ReadImages().size(), 3u);
  EXPECT_EQ(db.ReadFailedImages().size(), 2u);
}

TEST(FeaturesCommand, ChangedOptionsAreRefusedUnlessOverwrite) {
  TempDir dir;
  const std::string images = dir.Sub("images");
  REQUIRE_FOUNTAIN(images, 1);
  const std::string ws = dir.Sub("ws");
  ASSERT_EQ(RunVantage({"features", images, "-w", ws, "--quiet"}).exit_code, 0);

  const ChildResult refused =
      RunVantage({"features", images, "-w", ws, "--max-features", "100"});
  EXPECT_EQ(refused.exit_code, 2) << refused.out;
  EXPECT_NE(refused.out.find(ws), std::string::npos) << refused.out;
  EXPECT_NE(refused.out.find("max_features 8192 -> 100"), std::string::npos)
      << refused.out;

  const ChildResult rebuilt = RunVantage(
      {"features", images, "-w", ws, "--max-features", "100", "--overwrite"});
  ASSERT_EQ(rebuilt.exit_code, 0) << rebuilt.out;
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  ASSERT_EQ(db.ReadImages().size(), 1u);
  // 100 locations, some with a second orientation.
  EXPECT_GT(db.ReadImages()[0].num_keypoints, 100);
  EXPECT_LE(db.ReadImages()[0].num_keypoints, 200);
}

TEST(FeaturesCommand, ForeignDatabaseFileIsAnInputError) {
  TempDir dir;
  const std::string images = dir.Sub("images");
  REQUIRE_FOUNTAIN(images, 1);
  const std::string ws = dir.Sub("ws");
  fs::create_directories(ws);
  std::ofstream(ws + "/database.db") << "PNG? no, just text";
  for (bool overwrite : {false, true}) {
    std::vector<std::string> args = {"features", images, "-w", ws};
    if (overwrite) args.push_back("--overwrite");
    const ChildResult run = RunVantage(args);
    EXPECT_EQ(run.exit_code, 2) << run.out;
    EXPECT_NE(run.out.find(ws + "/database.db: "), std::string::npos)
        << run.out;
  }
  EXPECT_EQ(ReadFile(ws + "/database.db"), "PNG? no, just text");
}

TEST(FeaturesCommand, ReportJsonSummarisesTheRun) {
  TempDir dir;
  const std::string images = dir.Sub("images");
  REQUIRE_FOUNTAIN(images, 2);
  const std::string ws = dir.Sub("ws");
  const ChildResult run =
      RunVantage({"features", images, "-w", ws, "--intrinsics",
                  SmallFountainIntrinsics(kSide), "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const std::string report = ReadFile(ws + "/report.json");
  EXPECT_NE(report.find("\"images_extracted\": 2"), std::string::npos)
      << report;
  EXPECT_NE(report.find("\"camera_model\": \"PINHOLE\""), std::string::npos)
      << report;
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  const std::vector<WorkspaceCamera> cameras = db.ReadCameras();
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_TRUE(cameras[0].prior_focal_length);
  EXPECT_NEAR(cameras[0].camera.params[0], 2759.48 * kSide / 3072.0, 1e-6);
}

}  // namespace
}  // namespace vantage::testing
