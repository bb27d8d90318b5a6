#include "datasets/ground_truth.h"

#include <Eigen/LU>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "datasets/text_tokens.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using datasets_internal::TextTokens;

constexpr char kCameraSuffix[] = ".camera";

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Eigen::Matrix3d ReadMatrix(TextTokens& in, const std::string& what) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      m(r, c) = in.Number(what + " entry (" + std::to_string(r + 1) + "," +
                          std::to_string(c + 1) + ")");
    }
  }
  return m;
}

Eigen::Vector3d ReadVector(TextTokens& in, const std::string& what) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = in.Number(what);
  return v;
}

void CheckIntrinsics(const Eigen::Matrix3d& K, const TextTokens& in) {
  const bool last_row = std::abs(K(2, 0)) < 1e-9 && std::abs(K(2, 1)) < 1e-9 &&
                        std::abs(K(2, 2) - 1) < 1e-9;
  if (!last_row || !(K(0, 0) > 0) || !(K(1, 1) > 0) ||
      std::abs(K(1, 0)) > 1e-9) {
    in.Fail(
        "K is not an intrinsic matrix (expected fx s cx / 0 fy cy / 0 0 1 "
        "with fx, fy > 0)");
  }
}

// The files keep about 6 significant digits, so an exact rotation is off
// by ~1e-6; anything far beyond that is a different (or broken) matrix.
void CheckRotation(const Eigen::Matrix3d& R, const TextTokens& in) {
  const double off =
      (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off < 1e-3) || !(R.determinant() > 0)) {
    in.Fail("R is not a rotation (|R R^T - I| = " + std::to_string(off) +
            ", det = " + std::to_string(R.determinant()) + ")");
  }
}

void ExpectEnd(const TextTokens& in, const std::string& what) {
  if (!in.Done()) {
    in.Fail("unexpected data after " + what + " (" +
            std::to_string(in.Remaining()) + " more tokens)");
  }
}

// Shortest text that parses back to the same double.
std::string Format(double value) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, result.ptr);
}

void WriteRows(std::ostream& out, const Eigen::Matrix3d& m) {
  for (int r = 0; r < 3; ++r) {
    out << Format(m(r, 0)) << ' ' << Format(m(r, 1)) << ' ' << Format(m(r, 2))
        << '\n';
  }
}

// Writes through a temporary name and a rename, like the io/ writers.
template <typename Fill>
void WriteTextFile(const std::string& path, Fill fill) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot create " + tmp);
    fill(out);
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw InputError(path + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot rename " + tmp + ": " + ec.message());
  }
}

}  // namespace

GroundTruthCamera ReadStrechaCamera(const std::string& path) {
  TextTokens in(path);
  GroundTruthCamera camera;
  camera.K = ReadMatrix(in, "K");
  CheckIntrinsics(camera.K, in);
  camera.distortion = ReadVector(in, "distortion d");
  const Eigen::Matrix3d camera_to_world = ReadMatrix(in, "R");
  CheckRotation(camera_to_world, in);
  camera.pose.world_to_camera = camera_to_world.transpose();
  camera.pose.center = ReadVector(in, "centre C");
  camera.width = static_cast<int>(in.Integer("image width", 1, 1 << 30));
  camera.height = static_cast<int>(in.Integer("image height", 1, 1 << 30));
  ExpectEnd(in, "the image size");
  return camera;
}

GroundTruth ReadStrechaGroundTruth(const std::string& gt_dir) {
  fs::path dir(gt_dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(gt_dir + ": not a folder of Strecha .camera files");
  }
  if (fs::is_directory(dir / "gt", ec)) dir /= "gt";
  GroundTruth truth;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    const std::string file = entry.path().filename().string();
    if (!EndsWith(file, kCameraSuffix) || !entry.is_regular_file(ec)) continue;
    const std::string name =
        file.substr(0, file.size() - (sizeof(kCameraSuffix) - 1));
    if (name.empty()) continue;
    truth.emplace(name, ReadStrechaCamera(entry.path().string()));
  }
  if (ec) throw InputError(gt_dir + ": cannot list folder: " + ec.message());
  if (truth.empty()) {
    throw InputError(gt_dir + ": no NAME.camera files (Strecha ground truth)");
  }
  return truth;
}

GroundTruth ReadMiddleburyPar(const std::string& par_file) {
  TextTokens in(par_file);
  const int64_t count = in.Integer("camera count", 1, 1 << 24);
  GroundTruth truth;
  for (int64_t i = 0; i < count; ++i) {
    const std::string name =
        in.Word("image name of camera " + std::to_string(i + 1) + " of " +
                std::to_string(count));
    GroundTruthCamera camera;
    camera.K = ReadMatrix(in, name + ": K");
    CheckIntrinsics(camera.K, in);
    const Eigen::Matrix3d R = ReadMatrix(in, name + ": R");
    CheckRotation(R, in);
    const Eigen::Vector3d t = ReadVector(in, name + ": t");
    camera.pose.world_to_camera = R;
    camera.pose.center = -R.transpose() * t;
    if (!truth.emplace(name, camera).second) {
      in.Fail("image " + name + " is listed twice");
    }
  }
  ExpectEnd(in, std::to_string(count) + " cameras");
  return truth;
}

GroundTruth ReadGroundTruth(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return ReadStrechaGroundTruth(path);
  if (!fs::exists(path, ec)) {
    throw InputError(path + ": no such file or folder");
  }
  if (EndsWith(fs::path(path).filename().string(), "_par.txt")) {
    return ReadMiddleburyPar(path);
  }
  throw InputError(path +
                   ": unknown ground truth (expected a folder of Strecha "
                   "NAME.camera files or a Middlebury *_par.txt file)");
}

std::map<std::string, GroundTruthPose> GroundTruthPoses(
    const GroundTruth& truth) {
  std::map<std::string, GroundTruthPose> poses;
  for (const auto& [name, camera] : truth) poses.emplace(name, camera.pose);
  return poses;
}

Eigen::Matrix3d ReadKMatrix(const std::string& path) {
  TextTokens in(path);
  const Eigen::Matrix3d K = ReadMatrix(in, "K");
  CheckIntrinsics(K, in);
  ExpectEnd(in, "the 9 entries of K");
  return K;
}

Eigen::Matrix3d ScaleIntrinsics(const Eigen::Matrix3d& K, double sx,
                                double sy) {
  Eigen::Matrix3d scaled = K;
  scaled.row(0) *= sx;
  scaled.row(1) *= sy;
  // Row 0 times sx scaled cx too; now shift by the half-pixel terms.
  scaled(0, 2) = (K(0, 2) + 0.5) * sx - 0.5;
  scaled(1, 2) = (K(1, 2) + 0.5) * sy - 0.5;
  return scaled;
}

void WriteStrechaCamera(const GroundTruthCamera& camera,
                        const std::string& path) {
  WriteTextFile(path, [&](std::ostream& out) {
    WriteRows(out, camera.K);
    out << Format(camera.distortion[0]) << ' ' << Format(camera.distortion[1])
        << ' ' << Format(camera.distortion[2]) << '\n';
    WriteRows(out, camera.pose.world_to_camera.transpose());
    out << Format(camera.pose.center[0]) << ' ' << Format(camera.pose.center[1])
        << ' ' << Format(camera.pose.center[2]) << '\n';
    out << camera.width << ' ' << camera.height << '\n';
  });
}

void WriteKMatrix(const Eigen::Matrix3d& K, const std::string& path) {
  WriteTextFile(path, [&](std::ostream& out) { WriteRows(out, K); });
}

}  // namespace vantage
