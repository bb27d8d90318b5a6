// Reading and SIFT extraction of many images on a few threads, with bounded
// memory and results delivered in input order.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "features/extraction/sift_extractor.h"
#include "io/images/image_reader.h"
#include "pipeline/model/feature_types.h"

namespace vantage {

struct ExtractionResult {
  ImageInfo info;          // filled when ok()
  ImageFeatures features;  // filled when ok()
  double contrast = 0;     // GreyContrast of the image, when ok()
  std::string error;       // "PATH: reason" when the image was unusable
  bool ok() const { return error.empty(); }
};

// Reads (ReadImage) and extracts (ExtractSift) every image of `paths`, one
// image per task on `num_threads` workers (<= 0: all cores). At most
// num_threads decoded images are alive at once, and at most 2 * num_threads
// results wait undelivered. `on_done(index, result)` runs on the calling
// thread in input order, so callers write deterministically. A bad image
// gives a result with `error` set and the run goes on; invalid options throw
// InputError before any work, and an exception from `on_done` stops the
// workers and propagates.
void ExtractImagesInParallel(
    const std::vector<std::string>& paths, const SiftOptions& options,
    int num_threads,
    const std::function<void(size_t index, ExtractionResult result)>& on_done);

// The same with a mask per image (io/images/image_mask.h; "" for none, else
// as many as `paths`), read as each image is and handed to ExtractSift. A
// mask that cannot be read or is not of its image's size is the user's
// error for the whole run, not a bad image: its InputError propagates from
// here (callers check the masks before, so this is a file changed since).
void ExtractImagesInParallel(
    const std::vector<std::string>& paths,
    const std::vector<std::string>& mask_paths, const SiftOptions& options,
    int num_threads,
    const std::function<void(size_t index, ExtractionResult result)>& on_done);

}  // namespace vantage
