// End to end: a model made from the real fountain-P11 ground truth (the
// embedded sample's gt/, the same poses as the full set), perturbed by
// known amounts and moved by a random similarity, written as COLMAP text,
// then evaluated in process (EvaluatePoses) and by `vantage evaluate`.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "datasets/evaluation.h"
#include "datasets/ground_truth.h"
#include "io/models/colmap_model.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kGt = std::string(VANTAGE_SAMPLE_DIR) + "/fountain-P11/gt";
const double kAngleDeg = 0.2;  // rotation perturbation of two images
const double kOffset = 0.002;  // centre perturbation of two others (m)
const double kScale = 0.37;    // of the similarity applied to the model
const char kMissing[] = "0007.jpg";

// The ground truth as a model, with images 0002 and 0008 rotated by +-0.2
// degrees about one axis (so the best aligning rotation is unchanged and
// their errors are exactly 0.2 degrees), the centres of 0004 and 0009
// moved by +-2 mm, 0007 left out, and everything mapped by X -> s Q X + d.
Reconstruction PerturbedModel(const GroundTruth& truth) {
  std::mt19937 rng(42);
  std::normal_distribution<double> normal;
  const Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng),
                             normal(rng));
  const Eigen::Matrix3d Q = q.normalized().toRotationMatrix();
  const Eigen::Vector3d d(3, -1, 2);
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -0.5).normalized();
  const Eigen::Vector3d offset = Eigen::Vector3d(0.3, -1, 0.6).normalized();

  Reconstruction model;
  const GroundTruthCamera& first = truth.begin()->second;
  Camera camera;
  camera.model = CameraModelId::kPinhole;
  camera.width = first.width;
  camera.height = first.height;
  camera.params = {first.K(0, 0), first.K(1, 1), first.K(0, 2), first.K(1, 2)};
  const CameraId camera_id = model.AddCamera(camera);
  for (const auto& [name, gt] : truth) {
    if (name == kMissing) continue;
    // The stored R is orthonormal to ~1e-6 only; a pose needs a rotation,
    // else its centre would move with the projection onto one.
    Eigen::Matrix3d w2c = Eigen::Quaterniond(gt.pose.world_to_camera)
                              .normalized()
                              .toRotationMatrix();
    Eigen::Vector3d centre = gt.pose.center;
    const double angle = kAngleDeg * M_PI / 180;
    if (name == "0002.jpg") w2c = w2c * Eigen::AngleAxisd(angle, axis);
    if (name == "0008.jpg") w2c = w2c * Eigen::AngleAxisd(-angle, axis);
    if (name == "0004.jpg") centre += kOffset * offset;
    if (name == "0009.jpg") centre -= kOffset * offset;
    // In the moved world: x_cam = w2c Q^T (Y - d) / s for Y = s Q X + d.
    const Eigen::Matrix3d r = w2c * Q.transpose();
    const Eigen::Vector3d c = kScale * Q * centre + d;
    Image image;
    image.name = name;
    image.camera_id = camera_id;
    image.pose = Pose::FromRotationTranslation(r, -r * c);
    model.AddImage(image);
  }
  return model;
}

std::map<std::string, Pose> PosesOf(const Reconstruction& model) {
  std::map<std::string, Pose> poses;
  for (const auto& [id, image] : model.images()) poses[image.name] = image.pose;
  return poses;
}

// Residuals of aligning the perturbed centres onto the true ones, with
// no similarity in the way: what the evaluation must find, since a
// similarity of the whole model changes none of them.
std::map<std::string, double> ExpectedPositionErrors(const GroundTruth& truth) {
  const Eigen::Vector3d offset = Eigen::Vector3d(0.3, -1, 0.6).normalized();
  std::vector<std::string> names;
  for (const auto& [name, gt] : truth) {
    if (name != kMissing) names.push_back(name);
  }
  Eigen::Matrix3Xd src(3, names.size()), dst(3, names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    dst.col(i) = truth.at(names[i]).pose.center;
    src.col(i) = dst.col(i);
    if (names[i] == "0004.jpg") src.col(i) += kOffset * offset;
    if (names[i] == "0009.jpg") src.col(i) -= kOffset * offset;
  }
  const Eigen::Matrix4d sim = Eigen::umeyama(src, dst, true);
  std::map<std::string, double> errors;
  for (size_t i = 0; i < names.size(); ++i) {
    errors[names[i]] =
        ((sim * src.col(i).homogeneous()).head<3>() - dst.col(i)).norm();
  }
  return errors;
}

void ExpectErrorsMatchPerturbation(
    const std::string& name, double rotation, double position,
    const std::map<std::string, double>& expected) {
  SCOPED_TRACE(name);
  // The ground truth keeps 6 digits, so its rotations are orthonormal to
  // ~1e-6 only: an unperturbed image shows ~1e-5 degrees.
  const bool rotated = name == "0002.jpg" || name == "0008.jpg";
  EXPECT_NEAR(rotation, rotated ? kAngleDeg : 0.0, 1e-4);
  EXPECT_NEAR(position, expected.at(name), 1e-9);
  // The alignment absorbs part of a moved centre's offset and spreads it
  // over the others (10 images, 7 degrees of freedom).
  if (name == "0004.jpg" || name == "0009.jpg") {
    EXPECT_GT(position, 0.6 * kOffset);
    EXPECT_LT(position, 1.05 * kOffset);
  } else {
    EXPECT_LT(position, 0.4 * kOffset);
  }
}

class EvaluateTest : public TempDirTest {
 protected:
  // Runs the binary; returns its exit code, stdout and stderr.
  int Run(const std::string& args, std::string* out, std::string* err) {
    const std::string out_file = (dir_ / "stdout").string();
    const std::string err_file = (dir_ / "stderr").string();
    const std::string command = std::string(VANTAGE_BINARY) + " " + args +
                                " >" + out_file + " 2>" + err_file;
    const int status = std::system(command.c_str());
    std::ifstream o(out_file), e(err_file);
    *out = std::string(std::istreambuf_iterator<char>(o), {});
    *err = std::string(std::istreambuf_iterator<char>(e), {});
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

TEST_F(EvaluateTest, ErrorsMatchThePerturbation) {
  const GroundTruth truth = ReadStrechaGroundTruth(kGt);
  ASSERT_EQ(truth.size(), 11u);
  const auto expected = ExpectedPositionErrors(truth);
  // Through the files, as the command does.
  WriteColmapText(PerturbedModel(truth), (dir_ / "sparse").string());
  const auto e =
      EvaluatePoses(PosesOf(ReadColmapText((dir_ / "sparse").string())),
                    GroundTruthPoses(truth));
  ASSERT_TRUE(e.has_value());
  ASSERT_EQ(e->images.size(), 10u);
  ASSERT_EQ(e->missing, std::vector<std::string>{kMissing});
  EXPECT_NEAR(e->scale, 1 / kScale, 1e-3);
  for (const ImagePoseError& image : e->images) {
    ExpectErrorsMatchPerturbation(image.name, image.rotation_deg,
                                  image.position, expected);
  }
  EXPECT_NEAR(e->max_rotation_deg, kAngleDeg, 1e-4);
}

TEST_F(EvaluateTest, CommandPrintsTableAndWritesJson) {
  const GroundTruth truth = ReadStrechaGroundTruth(kGt);
  const auto expected = ExpectedPositionErrors(truth);
  WriteColmapText(PerturbedModel(truth), (dir_ / "out" / "sparse").string());
  const std::string json = (dir_ / "eval.json").string();
  std::string out, err;
  ASSERT_EQ(Run("evaluate " + (dir_ / "out").string() + " --gt " + kGt +
                    " --json " + json,
                &out, &err),
            0)
      << err;
  EXPECT_NE(out.find("10 of 11 ground-truth images"), std::string::npos) << out;
  EXPECT_NE(out.find("missing from the model (1): 0007.jpg"), std::string::npos)
      << out;
  EXPECT_NE(out.find("\n0002.jpg "), std::string::npos) << out;
  EXPECT_NE(out.find("\nmedian "), std::string::npos) << out;

  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["images"].size(), 10u);
  for (const nlohmann::json& image : j["images"]) {
    ExpectErrorsMatchPerturbation(image["name"], image["rotation_deg"],
                                  image["position"], expected);
  }
  EXPECT_EQ(j["missing"], nlohmann::json::array({kMissing}));
  EXPECT_EQ(j["summary"]["num_evaluated"], 10);
  EXPECT_NEAR(j["summary"]["max_rotation_deg"].get<double>(), kAngleDeg, 1e-4);
  EXPECT_FALSE(fs::exists(json + ".tmp"));

  // --quiet prints nothing; the JSON is still written.
  fs::remove(json);
  ASSERT_EQ(Run("evaluate " + (dir_ / "out" / "sparse").string() + " --gt " +
                    kGt + " --json " + json + " --quiet",
                &out, &err),
            0);
  EXPECT_EQ(out, "");
  EXPECT_TRUE(fs::exists(json));
}

TEST_F(EvaluateTest, BadInputExitsWithCodeTwoAndOneLine) {
  const GroundTruth truth = ReadStrechaGroundTruth(kGt);
  WriteColmapText(PerturbedModel(truth), (dir_ / "sparse").string());
  std::string out, err;
  const std::string missing = (dir_ / "no-such-gt").string();
  EXPECT_EQ(Run("evaluate " + dir_.string() + " --gt " + missing, &out, &err),
            2);
  EXPECT_EQ(err, "vantage: error: " + missing + ": no such file or folder\n");

  const std::string empty = (dir_ / "empty").string();
  fs::create_directories(empty);
  EXPECT_EQ(Run("evaluate " + empty + " --gt " + kGt, &out, &err), 2);
  EXPECT_NE(err.find("no COLMAP text model"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

}  // namespace
}  // namespace vantage
