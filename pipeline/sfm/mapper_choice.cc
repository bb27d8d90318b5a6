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
  }
  return "auto";
}

std::optional<MapperChoice> ParseMapperChoice(const std::string& text) {
  for (MapperChoice c : {MapperChoice::kAuto, MapperChoice::kIncremental,
                         MapperChoice::kGlobal}) {
    if (text == ToString(c)) return c;
  }
  return std::nullopt;
}

MapperChoice ResolveMapperChoice(MapperChoice choice, const MapperInput& input,
                                 bool sequence) {
  if (choice != MapperChoice::kAuto) return choice;
  // Measured (2 cores, the defaults, mapping time and mean error):
  //  - fountain-P11 / Herz-Jesus-P8 (11 / 8 images, K given): global and
  //    incremental agree to 1.02x in median rotation and position error;
  //    mapping 0.8 / 0.4 s against 1.8 / 0.8 s: seconds either way;
  //  - bonsai (292 images round an object): both all 292 in one model, the
  //    loop closed (loop pairs 0.080 / 0.082 deg median), global 39 s at
  //    0.417 px, incremental 130 s at 0.403 px;
  //  - beer-can video (100 frames, sequential pairs: a chain): both 100 in
  //    one model, global 7.9 s at 0.712 px, incremental 4.8 s at 0.667 px;
  //  - a synthetic street of 300 images (a chain of short tracks): global
  //    0.5 deg median rotation error, incremental 0.026 deg.
  // So the incremental mapper below 200 images, where it costs at most a
  // minute or two and is as accurate or more, and on chains at any size,
  // whose positions the global step pins down poorly; the global mapper on
  // larger folders that are not sequences, where its cost per image stays
  // flat.
  constexpr size_t kGlobalFromImages = 200;
  return input.images.size() >= kGlobalFromImages && !sequence
             ? MapperChoice::kGlobal
             : MapperChoice::kIncremental;
}

MapperResult RunMapper(const MapperInput& input, MapperChoice choice,
                       const MapperOptions& options,
                       const GlobalMapperOptions& global,
                       const MapperCallbacks& callbacks) {
  if (ResolveMapperChoice(choice, input, false) == MapperChoice::kGlobal) {
    return RunGlobalMapper(input, options, global, callbacks);
  }
  return RunIncrementalMapper(input, options, callbacks);
}

}  // namespace vantage
