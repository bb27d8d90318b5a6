// Reads what the mapper needs from a workspace: cameras, images with their
// keypoints, and the verified pairs.
#pragma once

#include "io/workspace/workspace_database.h"
#include "pipeline/model/mapper_input.h"

namespace vantage {

MapperInput LoadMapperInput(WorkspaceDatabase& db);

}  // namespace vantage
