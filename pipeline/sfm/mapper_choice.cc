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
  //  - synthetic streets (tools/bench-large: a chain of short tracks):
  //    at 300 images global 0.028 deg / 0.73% of the extent median errors
  //    against the incremental's 0.026 deg / 0.026%; at 1,000 images
  //    global 1.6 deg / 17.9%: its positions drift along a chain.
  // The global mapper is the faster on a well-connected folder, but a
  // chain (a street, a corridor, a video) is not told from the view graph
  // reliably yet, and there it is wrong, not just slower. So `auto` keeps
  // the incremental mapper everywhere until the global mapper can check
  // its own layout (e.g. the pairs' translation directions against the
  // model's); `--mapper global` is there to choose it.
  (void)input;
  (void)sequence;
  return MapperChoice::kIncremental;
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
