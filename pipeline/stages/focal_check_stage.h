// The focal lengths of a workspace checked against its verified pairs,
// after matching (see focal_self_calibration.h for how). The outcome is
// stored in the workspace (meta "focal_calibration", cleared with the
// matches); the cameras themselves keep their priors, and
// ReadCalibratedCameras applies the replacements. The pairs of every
// camera whose focal length was replaced are verified again with it, so
// that a wrong prior or a guess does not leave them judged by a
// fundamental matrix alone. Resumable: a killed run redoes only the
// re-verification it did not finish.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "features/geometry/two_view_verification.h"
#include "io/workspace/workspace_database.h"
#include "pipeline/base/progress.h"

namespace vantage {

struct FocalCheckSummary {
  nlohmann::json cameras = nlohmann::json::array();  // per camera decisions
  int pairs_reverified = 0;
  double seconds = 0;
};

// `verification` and `num_threads` as the matching stage's; its seed is
// mixed with each pair id as there.
FocalCheckSummary CheckFocalLengths(WorkspaceDatabase& db,
                                    const VerificationOptions& verification,
                                    int num_threads, std::ostream& log,
                                    ProgressMode mode);

// The workspace's cameras with the focal lengths the check replaced (and
// prior_focal_length set for them: they are estimates from the data).
std::vector<WorkspaceCamera> ReadCalibratedCameras(WorkspaceDatabase& db);

}  // namespace vantage
