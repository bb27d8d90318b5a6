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

MapperChoice ResolveMapperChoice(MapperChoice choice,
                                 const MapperInput& input) {
  if (choice != MapperChoice::kAuto) return choice;
  // Placeholder until measured: the incremental mapper below this many
  // images.
  constexpr size_t kGlobalFromImages = 100;
  return input.images.size() >= kGlobalFromImages ? MapperChoice::kGlobal
                                                  : MapperChoice::kIncremental;
}

MapperResult RunMapper(const MapperInput& input, MapperChoice choice,
                       const MapperOptions& options,
                       const GlobalMapperOptions& global,
                       const MapperCallbacks& callbacks) {
  if (ResolveMapperChoice(choice, input) == MapperChoice::kGlobal) {
    return RunGlobalMapper(input, options, global, callbacks);
  }
  return RunIncrementalMapper(input, options, callbacks);
}

}  // namespace vantage
