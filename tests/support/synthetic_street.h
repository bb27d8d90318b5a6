// A synthetic street for the clustered mapper's tests: a camera path
// long enough to be cut into clusters, 150 points an image seen 5 times
// on average at 0.5 px noise, relative poses estimated where the
// generator left none.
#pragma once

#include "datasets/synthetic_mapper_input.h"
#include "pipeline/sfm/incremental_mapper.h"
#include "pipeline/sfm/relative_rotations.h"

namespace vantage::testing {

inline SyntheticMapperData SyntheticStreet(int images, int seed) {
  SyntheticSceneOptions o;
  o.num_cameras = images;
  o.num_points = images * 150;
  o.model = CameraModelId::kPinhole;
  o.width = 1024;
  o.height = 768;
  o.focal = 800;
  o.noise_px = 0.5;
  o.mean_track_length = 5;
  o.seed = seed;
  auto data = MakeSyntheticMapperInput(o, 0.02, 1);
  EstimateMissingRelativePoses(&data.input, MapperOptions().init_max_error_px,
                               2, 1);
  return data;
}

}  // namespace vantage::testing
