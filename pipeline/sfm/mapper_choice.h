// Which mapper builds the models: incremental (one image at a time, the
// most robust on small or weakly connected folders), global (all cameras
// at once: cost per image that stays flat on large ones), clustered (the
// global mapper on overlapping clusters, merged: clustered_mapper.h) or
// auto, which
// chooses by the folder's size and whether its focal lengths are known
// (the rule and the measurements behind it are in ResolveMapperChoice).
#pragma once

#include <optional>
#include <string>

#include "pipeline/sfm/clustered_mapper.h"
#include "pipeline/sfm/global_mapper.h"
#include "pipeline/sfm/incremental_mapper.h"

namespace vantage {

enum class MapperChoice { kAuto, kIncremental, kGlobal, kClustered };

const char* ToString(MapperChoice choice);
// "auto", "incremental", "global", "clustered"; nullopt otherwise.
std::optional<MapperChoice> ParseMapperChoice(const std::string& text);

// The mapper `auto` stands for on this input (the others stand for
// themselves). `sequence`: the pairs were chosen as a sequence's
// neighbours (a video, or --matcher sequential), so the view graph is a
// chain.
MapperChoice ResolveMapperChoice(MapperChoice choice, const MapperInput& input,
                                 bool sequence = false);

// The share of the input's images whose camera's focal length is neither
// given nor trusted (EXIF, or measured by the focal check): a guess.
double GuessedFocalShare(const MapperInput& input);

// `choice` is used as resolved (auto: by the input's size alone).
MapperResult RunMapper(const MapperInput& input, MapperChoice choice,
                       const MapperOptions& options,
                       const GlobalMapperOptions& global,
                       const MapperCallbacks& callbacks = {});

}  // namespace vantage
