#include "tests/pipeline/stages/pipeline_test_util.h"

#include <fcntl.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace vantage::testing {
namespace {

namespace fs = std::filesystem;

std::vector<char*> Argv(const std::vector<std::string>& args) {
  static std::string binary = VANTAGE_BINARY;
  std::vector<char*> argv = {binary.data()};
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  return argv;
}

}  // namespace

std::string FountainDir() {
  const std::string dir =
      std::string(VANTAGE_SHARED_DATASETS) + "/strecha/fountain-P11";
  return fs::is_directory(dir + "/images") ? dir : "";
}

bool WriteSmallFountain(const std::string& dir, int count, int max_side) {
  const std::string fountain = FountainDir();
  if (fountain.empty()) return false;
  fs::create_directories(dir);
  for (int i = 0; i < count; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%04d.jpg", i);
    const cv::Mat full = cv::imread(fountain + "/images/" + name);
    if (full.empty()) return false;
    const double scale =
        static_cast<double>(max_side) / std::max(full.cols, full.rows);
    cv::Mat small;
    cv::resize(full, small, cv::Size(), scale, scale, cv::INTER_AREA);
    if (!cv::imwrite(dir + "/" + name, small)) return false;
  }
  return true;
}

std::string SmallFountainIntrinsics(int max_side) {
  // fountain-P11/K.txt, for 3072 x 2048 images.
  std::ifstream in(FountainDir() + "/K.txt");
  double k[9] = {};
  for (double& v : k) in >> v;
  const double s = max_side / 3072.0;
  std::ostringstream out;
  out.precision(10);
  out << k[0] * s << "," << k[4] * s << "," << k[2] * s << "," << k[5] * s;
  return out.str();
}

int StartVantage(const std::vector<std::string>& args,
                 const std::string& log_path) {
  std::vector<char*> argv = Argv(args);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int WaitChild(int pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

ChildResult RunVantage(const std::vector<std::string>& args) {
  TempDir dir;
  const std::string log = dir.Sub("log.txt");
  ChildResult result;
  result.exit_code = WaitChild(StartVantage(args, log));
  result.out = ReadFile(log);
  return result;
}

int CountRows(const std::string& database, const std::string& table) {
  if (!fs::exists(database)) return -1;
  sqlite3* db = nullptr;
  int count = -1;
  if (sqlite3_open_v2(database.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) ==
      SQLITE_OK) {
    sqlite3_busy_timeout(db, 1000);
    sqlite3_stmt* stmt = nullptr;
    const std::string sql = "SELECT count(*) FROM " + table;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW) {
      count = sqlite3_column_int(stmt, 0);
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return count;
}

std::string DumpWorkspace(const std::string& folder) {
  WorkspaceDatabase db(folder, WorkspaceDatabase::OpenMode::kExisting);
  std::ostringstream out;
  out.precision(17);
  for (const WorkspaceCamera& c : db.ReadCameras()) {
    out << "camera " << c.camera.camera_id << " "
        << static_cast<int>(c.camera.model) << " " << c.camera.width << "x"
        << c.camera.height << " " << c.prior_focal_length << " "
        << c.grouping_key;
    for (double p : c.camera.params) out << " " << p;
    out << "\n";
  }
  for (const WorkspaceImage& image : db.ReadImages()) {
    out << "image " << image.image_id << " " << image.name << " "
        << image.camera_id << " " << image.width << "x" << image.height << " "
        << image.exif_json << "\n";
    for (const Keypoint& k : db.ReadKeypoints(image.image_id)) {
      out << k.x << " " << k.y << " " << k.scale << " " << k.orientation << " "
          << int(k.color[0]) << " " << int(k.color[1]) << " " << int(k.color[2])
          << "\n";
    }
    const Descriptors d = db.ReadDescriptors(image.image_id);
    out << "descriptors " << d.rows() << " hash "
        << std::hash<std::string_view>()(std::string_view(
               reinterpret_cast<const char*>(d.data()), d.size()))
        << "\n";
  }
  for (const FailedImage& f : db.ReadFailedImages()) {
    out << "failed " << f.name << " " << f.reason << "\n";
  }
  for (const PairSummary& p : db.ReadPairSummaries()) {
    out << "pair " << p.pair_id;
    for (const FeatureMatch& m : db.ReadMatches(p.pair_id)) {
      out << " " << m.idx1 << ":" << m.idx2;
    }
    const TwoViewGeometry g = *db.ReadTwoViewGeometry(p.pair_id);
    const Eigen::IOFormat flat(Eigen::FullPrecision, Eigen::DontAlignCols, " ",
                               " ");
    out << "\ngeometry " << static_cast<int>(g.type) << " E "
        << g.E.format(flat) << " F " << g.F.format(flat) << " H "
        << g.H.format(flat) << " R " << g.R.format(flat) << " t "
        << g.t.format(flat) << " " << g.has_relative_pose << " "
        << g.num_inliers_E << " " << g.num_inliers_F << " " << g.num_inliers_H
        << " " << g.triangulation_angle_deg;
    for (const FeatureMatch& m : g.inlier_matches) {
      out << " " << m.idx1 << ":" << m.idx2;
    }
    out << "\n";
  }
  return out.str();
}

std::string FirstDifference(const std::string& a, const std::string& b) {
  std::istringstream in_a(a), in_b(b);
  std::string line_a, line_b;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(in_a, line_a));
    const bool more_b = static_cast<bool>(std::getline(in_b, line_b));
    if (!more_a && !more_b) return "";
    if (!more_a || !more_b || line_a != line_b) {
      return "line " + std::to_string(line) + ":\n  " +
             (more_a ? line_a.substr(0, 200) : "(end)") + "\n  " +
             (more_b ? line_b.substr(0, 200) : "(end)");
    }
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace vantage::testing
