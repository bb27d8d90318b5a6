#include "pipeline/model/camera_model.h"

namespace vantage {

namespace {
const std::vector<CameraModelInfo>& ModelTable() {
  static const std::vector<CameraModelInfo> table = {
      {CameraModelId::kPinhole,
       "PINHOLE",
       4,
       "fx,fy,cx,cy",
       {0, 1},
       {2, 3},
       {}},
      {CameraModelId::kSimpleRadial,
       "SIMPLE_RADIAL",
       4,
       "f,cx,cy,k",
       {0},
       {1, 2},
       {3}},
      {CameraModelId::kRadial,
       "RADIAL",
       5,
       "f,cx,cy,k1,k2",
       {0},
       {1, 2},
       {3, 4}},
      {CameraModelId::kBal, "BAL", 3, "f,k1,k2", {0}, {}, {1, 2}},
  };
  return table;
}
}  // namespace

const CameraModelInfo& ModelInfo(CameraModelId id) {
  return ModelTable()[static_cast<int>(id)];
}

std::optional<CameraModelId> ModelFromName(const std::string& name) {
  for (const CameraModelInfo& info : ModelTable()) {
    if (name == info.name) return info.id;
  }
  return std::nullopt;
}

const std::vector<CameraModelId>& AllCameraModels() {
  static const std::vector<CameraModelId> all = {
      CameraModelId::kPinhole, CameraModelId::kSimpleRadial,
      CameraModelId::kRadial, CameraModelId::kBal};
  return all;
}

}  // namespace vantage
