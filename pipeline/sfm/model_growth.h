// The steps both mappers share once a model has its first poses: growing
// it by PnP registration until no image can be added, the final
// refinement with covariance, merging models that share points, and the
// result (models largest first, why each image is in none). Internal to
// pipeline/sfm: RunIncrementalMapper and RunGlobalMapper drive them.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "pipeline/sfm/incremental_mapper.h"
#include "pipeline/sfm/model_builder.h"

namespace vantage::internal {

// One line for the log, if the caller wants it.
void Note(const MapperCallbacks& callbacks, const std::string& text);

// Registers images into `builder` until none can be added (the normal PnP
// pass, then the relaxed one, then re-triangulation and both again), then
// refines: adjust, filter, re-triangulate, adjust, filter, adjust with
// covariance. `failures` gets why an image could not be registered.
MapperModel GrowModel(ModelBuilder& builder, const MapperOptions& options,
                      const MapperCallbacks& callbacks, size_t model_index,
                      size_t total_images,
                      std::map<ImageId, std::string>* failures);

// Merges models pairwise, largest first, until no pair aligns.
void MergeModels(const MapperInput& input, const TrackSet& tracks,
                 const MapperOptions& options, const MapperCallbacks& callbacks,
                 std::vector<MapperModel>* models,
                 std::map<ImageId, std::string>* failures);

// Sorts the models largest first, drops those below min_model_images and
// says why each image is in no model (`init_failure`: why no further model
// could start, added to "not connected" images).
void FinishMapperResult(const MapperInput& input, const MapperOptions& options,
                        std::vector<MapperModel> models,
                        std::map<ImageId, std::string> failures,
                        const std::string& init_failure, MapperResult* result);

}  // namespace vantage::internal
