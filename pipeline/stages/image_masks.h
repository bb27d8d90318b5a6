// `--masks DIR` of the feature stage: which images have a mask (COLMAP's
// convention, io/images/image_mask.h), every mask of the run checked
// before anything is written, and what the workspace remembers of them.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vantage {

struct ImageMasks {
  std::string dir;  // empty: no --masks
  // SHA-256 over the name and the file's SHA-256 of every mask of the
  // folder's images (all of them, not one shard's block, so that every
  // shard of one folder agrees); empty when no image has a mask, which
  // extracts exactly as without --masks.
  std::string digest;
  // Of this run's images (a shard's block): the mask file and the share
  // of the image it ignores, by image name.
  std::map<std::string, std::string> path_by_image;
  std::map<std::string, double> masked_share;
  int images_without_mask = 0;

  // The mask of an image, "" if it has none.
  std::string PathOf(const std::string& image_name) const;
  // The report's "masks" section.
  nlohmann::json ToJson() const;
};

// `paths` without the files under `mask_dir`, for a mask folder kept
// inside the image folder: its masks are not photos of the scene. All of
// `paths` when `mask_dir` is empty or elsewhere.
std::vector<std::string> WithoutMaskFiles(const std::vector<std::string>& paths,
                                          const std::string& mask_dir);

// Finds the masks in `mask_dir` of the images `all_paths` of `image_dir`,
// hashes them, and decodes and checks those of `mine` (a subset) against
// their image's size, on `threads` threads. Throws InputError naming the
// file for a DIR that is not a readable folder, and for a mask of `mine`
// that cannot be read or is not of its image's width and height (the first
// in name order). An image without DIR/NAME.png is used whole, as COLMAP
// does. An empty `mask_dir` gives empty ImageMasks.
ImageMasks FindImageMasks(const std::string& mask_dir,
                          const std::string& image_dir,
                          const std::vector<std::string>& all_paths,
                          const std::vector<std::string>& mine, int threads);

}  // namespace vantage
