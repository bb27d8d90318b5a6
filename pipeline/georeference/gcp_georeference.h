// Internal to pipeline/georeference: the ground-control-point path of
// Georeference (georeference.h). Each GCP is triangulated (DLT) from its
// marked pixels in the registered images; the model is moved by a robust
// similarity from the control points onto their surveyed ENU positions;
// then one bundle adjustment refines the whole model with the control
// points in it, their marked pixels as reprojection residuals and their
// surveyed positions as priors of sigma --gcp-sigma metres (Ceres: our
// native solver carries no prior terms). Check points stay out of both
// fits and are triangulated again in the final model: their residuals
// measure it.
#pragma once

#include <nlohmann/json.hpp>

#include "pipeline/georeference/georeference.h"

namespace vantage::georeference_internal {

nlohmann::json GeoreferenceByGcps(const PreparedGeoreference& prepared,
                                  Reconstruction* model);

}  // namespace vantage::georeference_internal
