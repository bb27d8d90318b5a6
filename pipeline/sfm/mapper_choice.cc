#include "pipeline/sfm/mapper_choice.h"

namespace vantage {

const char* ToString(MapperChoice choice) {
  switch (choice) {
    case MapperChoice::kAuto:
      return "auto";
    case MapperChoice::kIncremental:
      return "incremental";
    case MapperChoice::kGlobal:
      return "global";
    case MapperChoice::kClustered:
      return "clustered";
  }
  return "auto";
}

std::optional<MapperChoice> ParseMapperChoice(const std::string& text) {
  for (MapperChoice c : {MapperChoice::kAuto, MapperChoice::kIncremental,
                         MapperChoice::kGlobal, MapperChoice::kClustered}) {
    if (text == ToString(c)) return c;
  }
  return std::nullopt;
}

MapperChoice ResolveMapperChoice(MapperChoice choice, const MapperInput& input,
                                 bool sequence) {
  if (choice != MapperChoice::kAuto) return choice;
  // The principle: the incremental mapper's cost per image grows with the
  // model (each registration adjusts a neighbourhood, and the whole model
  // is adjusted at geometric intervals), the global mapper's stays about
  // flat, and where both are measured their poses agree (README
  // "Mappers"). Below a hundred images the incremental mapper takes
  // seconds and is the more proven on odd folders (few pairs per image,
  // cameras of unknown focal length), so it keeps them. A sequence (a
  // video, --matcher sequential) joins each image only to its neighbours
  // in time: there the global steps see no long pairs to hold the chain
  // (measured on a phone video: less accurate and slower), so it stays
  // incremental too. A part of the view graph the global steps cannot
  // place goes to the incremental mapper anyway.
  constexpr size_t kGlobalFromImages = 100;
  if (sequence || input.images.size() < kGlobalFromImages) {
    return MapperChoice::kIncremental;
  }
  // The global mapper averages the pairs' relative rotations, each taken
  // from an essential matrix made with the two cameras' focal lengths; a
  // focal length that is only a guess (no EXIF, the pairs' data
  // inconclusive: internet photos, crops, exports) bends those rotations
  // by degrees, the triangle check then removes most pairs and the folder
  // falls apart (a 150-photo internet-like folder: 98 images in 4 models
  // against the incremental mapper's 149 in one, README "Mappers"). The
  // incremental mapper refines each focal length as it registers. A pair
  // is sound when both its cameras are, so with a share u of guessed
  // images about 1 - (1 - u)^2 of the pairs are suspect; at u = 10% that
  // is a fifth, well inside rotation averaging's measured breakdown point
  // (35% wrong pairs).
  constexpr double kMaxGuessedFocalShare = 0.1;
  if (GuessedFocalShare(input) > kMaxGuessedFocalShare) {
    return MapperChoice::kIncremental;
  }
  return MapperChoice::kGlobal;
}

double GuessedFocalShare(const MapperInput& input) {
  if (input.images.empty()) return 0;
  size_t guessed = 0;
  for (const MapperImage& image : input.images) {
    guessed += !FocalLengthTrusted(input, image.camera_id);
  }
  return static_cast<double>(guessed) / input.images.size();
}

MapperResult RunMapper(const MapperInput& input, MapperChoice choice,
                       const MapperOptions& options,
                       const GlobalMapperOptions& global,
                       const MapperCallbacks& callbacks) {
  switch (ResolveMapperChoice(choice, input)) {
    case MapperChoice::kGlobal:
      return RunGlobalMapper(input, options, global, callbacks);
    case MapperChoice::kClustered:
      return RunClusteredMapper(input, options, global, callbacks);
    default:
      break;
  }
  return RunIncrementalMapper(input, options, callbacks);
}

}  // namespace vantage
