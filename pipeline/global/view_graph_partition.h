// The view graph cut into overlapping clusters for the clustered mapper
// (pipeline/sfm/clustered_mapper.h): images are vertices, verified pairs
// edges weighted by their inliers, and METIS' k-way partition (multilevel
// coarsening, Karypis and Kumar) cuts it into ceil(n / max_images) parts
// of equal size (within METIS' 3% balance) while cutting the least inlier
// weight, i.e. the weakest links. Each part then takes in the images outside it
// most strongly linked to it, so that neighbouring clusters share images (and
// through them 3D points) to be aligned and merged by.
#pragma once

#include <vector>

#include "pipeline/model/mapper_input.h"

namespace vantage {

struct ViewGraphPartitionOptions {
  int max_images = 1000;  // per part (about) before the overlap is added
  // Images added to each part from outside, as a share of its size: the
  // merge aligns neighbouring clusters on the points their shared images
  // see, and a quarter gives each cut hundreds of such points at the
  // feature counts of ordinary photos.
  double overlap = 0.25;
  int seed = 0;  // METIS' own
};

// The clusters, each sorted by image id; one cluster (every image) when
// the graph needs no cut. Images in no pair are left out.
std::vector<std::vector<ImageId>> PartitionViewGraph(
    const MapperInput& input, const ViewGraphPartitionOptions& options);

}  // namespace vantage
