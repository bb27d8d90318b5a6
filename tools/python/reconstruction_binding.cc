// vantage.Reconstruction: a model read from a reconstruct output folder, a
// COLMAP text model or a BAL problem (io/models), seen from Python as NumPy
// arrays (copies: the arrays stay valid after the model changes), and
// written back as a COLMAP model folder that appears complete or not at
// all (io/files/staged_output_folder.h).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

#include "io/files/staged_output_folder.h"
#include "io/models/bal_io.h"
#include "io/models/colmap_binary_model.h"
#include "io/models/colmap_model.h"
#include "pipeline/base/error.h"
#include "pipeline/model/reconstruction.h"
#include "tools/python/bindings.h"

namespace py = pybind11;

namespace vantage::python {
namespace {

template <typename T>
py::array_t<T> Matrix(size_t rows, size_t cols) {
  return py::array_t<T>({rows, cols});
}

// A folder: the COLMAP model in it, in sparse/ or in sparse/0/ (our output
// folders hold it in sparse/, COLMAP's mapper in sparse/0/), text or
// binary, text first where both are; a file: a BAL problem.
Reconstruction ReadModel(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  const std::string p = path.string();
  std::error_code ec;
  if (!fs::exists(p, ec)) throw InputError(p + ": not found");
  if (!fs::is_directory(p, ec)) return ReadBal(p);
  for (const fs::path& dir : {path, path / "sparse", path / "sparse" / "0"}) {
    if (fs::exists(dir / "cameras.txt", ec)) {
      return ReadColmapText(dir.string());
    }
    if (fs::exists(dir / "cameras.bin", ec)) {
      return ReadColmapBinary(dir.string());
    }
  }
  throw InputError(p +
                   ": no COLMAP model (cameras, images, points3D as .txt or "
                   ".bin) in it, in sparse/ or in sparse/0/");
}

void WriteModel(const Reconstruction& model, const std::filesystem::path& path,
                bool binary, bool overwrite) {
  StagedOutputFolder folder(path.string(), overwrite);
  if (binary) {
    WriteColmapBinary(model, folder.path());
  } else {
    WriteColmapText(model, folder.path());
  }
  folder.Commit();
}

py::dict Cameras(const Reconstruction& model) {
  py::dict cameras;
  for (const auto& [id, camera] : model.cameras()) {
    py::dict c;
    c["model"] = ModelInfo(camera.model).name;
    c["width"] = camera.width;
    c["height"] = camera.height;
    c["params"] =
        py::array_t<double>(camera.params.size(), camera.params.data());
    c["param_names"] = ModelInfo(camera.model).param_names;
    cameras[py::int_(id)] = c;
  }
  return cameras;
}

// One row per image, in id order. R and t map world to camera
// (x_cam = R x_world + t, COLMAP's convention); q is R as a unit
// quaternion (w, x, y, z) with w >= 0, as COLMAP stores it.
py::dict Images(const Reconstruction& model) {
  const size_t n = model.images().size();
  py::array_t<uint32_t> ids(n), camera_ids(n);
  py::array_t<bool> registered(n);
  py::array_t<int64_t> points_seen(n);
  py::array_t<double> rotations({n, size_t{3}, size_t{3}});
  auto quaternions = Matrix<double>(n, 4);
  auto translations = Matrix<double>(n, 3);
  auto centers = Matrix<double>(n, 3);
  py::list names;
  auto id = ids.mutable_unchecked<1>();
  auto cam = camera_ids.mutable_unchecked<1>();
  auto reg = registered.mutable_unchecked<1>();
  auto seen = points_seen.mutable_unchecked<1>();
  auto r = rotations.mutable_unchecked<3>();
  auto q = quaternions.mutable_unchecked<2>();
  auto t = translations.mutable_unchecked<2>();
  auto c = centers.mutable_unchecked<2>();
  size_t i = 0;
  for (const auto& [image_id, image] : model.images()) {
    id(i) = image_id;
    cam(i) = image.camera_id;
    reg(i) = image.registered;
    seen(i) = NumPointsSeen(image);
    names.append(image.name);
    const Eigen::Matrix3d rotation = image.pose.Rotation();
    const Eigen::Vector3d translation = image.pose.Translation();
    const Eigen::Vector3d center = image.pose.Center();
    Eigen::Quaterniond quaternion(rotation);
    quaternion.normalize();
    if (quaternion.w() < 0) quaternion.coeffs() *= -1;
    q(i, 0) = quaternion.w();
    q(i, 1) = quaternion.x();
    q(i, 2) = quaternion.y();
    q(i, 3) = quaternion.z();
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) r(i, a, b) = rotation(a, b);
      t(i, a) = translation[a];
      c(i, a) = center[a];
    }
    ++i;
  }
  py::dict images;
  images["id"] = ids;
  images["name"] = names;
  images["camera_id"] = camera_ids;
  images["registered"] = registered;
  images["num_points3D"] = points_seen;
  images["R"] = rotations;
  images["q"] = quaternions;
  images["t"] = translations;
  images["center"] = centers;
  return images;
}

// One row per 3D point, in id order; track[i] is point i's (image_id,
// point2D_idx) pairs as a (k, 2) array.
py::dict Points(const Reconstruction& model) {
  const size_t n = model.points().size();
  py::array_t<uint64_t> ids(n);
  auto xyz = Matrix<double>(n, 3);
  auto rgb = Matrix<uint8_t>(n, 3);
  py::array_t<double> errors(n);
  py::array_t<int64_t> track_lengths(n);
  py::list tracks;
  auto id = ids.mutable_unchecked<1>();
  auto x = xyz.mutable_unchecked<2>();
  auto colour = rgb.mutable_unchecked<2>();
  auto error = errors.mutable_unchecked<1>();
  auto length = track_lengths.mutable_unchecked<1>();
  size_t i = 0;
  for (const auto& [point_id, point] : model.points()) {
    id(i) = point_id;
    for (int a = 0; a < 3; ++a) {
      x(i, a) = point.xyz[a];
      colour(i, a) = point.color[a];
    }
    error(i) = point.error;
    length(i) = static_cast<int64_t>(point.track.size());
    auto track = Matrix<uint32_t>(point.track.size(), 2);
    auto element = track.mutable_unchecked<2>();
    for (size_t k = 0; k < point.track.size(); ++k) {
      element(k, 0) = point.track[k].image_id;
      element(k, 1) = point.track[k].point2d_idx;
    }
    tracks.append(track);
    ++i;
  }
  py::dict points;
  points["id"] = ids;
  points["xyz"] = xyz;
  points["rgb"] = rgb;
  points["error"] = errors;
  points["track_length"] = track_lengths;
  points["track"] = tracks;
  return points;
}

}  // namespace

void RegisterReconstruction(py::module_& m) {
  py::class_<Reconstruction>(
      m, "Reconstruction",
      "Cameras, images (poses) and 3D points (xyz, colour, error, track).")
      .def_static(
          "read",
          [](const std::filesystem::path& path) {
            py::gil_scoped_release release;
            return ReadModel(path);
          },
          py::arg("path"),
          "A reconstruct output folder, a COLMAP model folder, text or binary "
          "(itself, sparse/ or sparse/0/) or a BAL problem file (.txt or "
          ".bz2). "
          "Raises vantage.InputError naming the file and the problem.")
      .def(
          "write",
          [](const Reconstruction& model, const std::filesystem::path& path,
             bool binary, bool overwrite) {
            py::gil_scoped_release release;
            WriteModel(model, path, binary, overwrite);
          },
          py::arg("path"), py::kw_only(), py::arg("binary") = false,
          py::arg("overwrite") = false,
          "A COLMAP model folder (cameras, images, points3D as .txt, or .bin "
          "with binary=True), written into a staging folder and renamed: "
          "complete or not at all. An existing folder is replaced only with "
          "overwrite=True.")
      .def(
          "write_bal",
          [](const Reconstruction& model, const std::filesystem::path& path) {
            py::gil_scoped_release release;
            WriteBal(model, path.string());
          },
          py::arg("path"), "A BAL problem file (.bz2 compresses).")
      .def_property_readonly("cameras", &Cameras,
                             "{camera_id: {model, width, height, params, "
                             "param_names}}")
      .def_property_readonly(
          "images", &Images,
          "{id, name, camera_id, registered, num_points3D, R (n,3,3), q "
          "(n,4: w x y z), t (n,3), center (n,3)}: one row per image in id "
          "order; R, t map world to camera (COLMAP's convention)")
      .def_property_readonly("points", &Points,
                             "{id, xyz (m,3), rgb (m,3 uint8), error (px), "
                             "track_length, track (list of (k,2) arrays of "
                             "image_id, point2D_idx)}, in id order")
      .def_property_readonly(
          "num_cameras",
          [](const Reconstruction& r) { return r.cameras().size(); })
      .def_property_readonly(
          "num_images",
          [](const Reconstruction& r) { return r.images().size(); })
      .def_property_readonly(
          "num_registered_images",
          [](const Reconstruction& r) { return r.NumRegisteredImages(); })
      .def_property_readonly(
          "num_points",
          [](const Reconstruction& r) { return r.points().size(); })
      .def_property_readonly(
          "num_observations",
          [](const Reconstruction& r) { return r.NumObservations(); })
      .def("rms_reprojection_error", &Reconstruction::RmsReprojectionError,
           "Root mean square reprojection error over every observation, px.")
      .def("__repr__", [](const Reconstruction& r) {
        return "<vantage.Reconstruction: " +
               std::to_string(r.cameras().size()) + " cameras, " +
               std::to_string(r.NumRegisteredImages()) + " / " +
               std::to_string(r.images().size()) + " images registered, " +
               std::to_string(r.points().size()) + " points>";
      });
}

}  // namespace vantage::python
