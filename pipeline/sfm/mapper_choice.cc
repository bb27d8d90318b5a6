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
                                 const MapperInput& /*input*/,
                                 bool /*sequence*/) {
  if (choice != MapperChoice::kAuto) return choice;
  // The principle: the global mapper places every camera at once from the
  // pairs, so its positions are as good as the view graph is rigid. On a
  // well-connected folder (an object walked round, a dense collection) it
  // is as accurate as the incremental mapper and several times faster;
  // along a chain (a street, a corridor, a video) its positions drift,
  // which is a wrong model, not a slower one. A chain is not yet told from
  // the view graph reliably (the pair selection says "sequence" only for
  // videos and --matcher sequential), so `auto` keeps the incremental
  // mapper until the global mapper can check its own layout (e.g. the
  // pairs' translation directions against the model's). The measurements
  // behind this are in README "Mappers"; --mapper global chooses it.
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
