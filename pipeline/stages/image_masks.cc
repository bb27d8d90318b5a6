#include "pipeline/stages/image_masks.h"

#include <filesystem>
#include <optional>
#include <set>

#include "io/images/image_mask.h"
#include "io/images/image_reader.h"
#include "pipeline/base/error.h"
#include "pipeline/base/parallel_for.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

using Size = std::pair<int, int>;

// The stored size of an image as its header says (exiv2, without
// decoding); nullopt when the header does not say.
std::optional<Size> HeaderSize(const std::string& path) {
  const ExifInfo exif = ReadExif(path);
  if (exif.header_width > 0 && exif.header_height > 0) {
    return Size(exif.header_width, exif.header_height);
  }
  return std::nullopt;
}

// The stored size of an image, decoded (images are used as stored,
// image_reader.h, so this is the size its mask must have); nullopt for an
// image that cannot be read, which the feature stage reports as a bad
// image with its own reason.
std::optional<Size> DecodedSize(const std::string& path) {
  try {
    ImageInfo info;
    ReadImage(path, &info);
    return Size(info.width, info.height);
  } catch (const InputError&) {
    return std::nullopt;
  }
}

// The mask decoded and checked against its image's size: the header's
// when it has one; decoding the image only when there is none or the mask
// disagrees with it (a header may describe a thumbnail), so that no mask
// is refused on the header's word alone. nullopt for an unreadable image.
std::optional<cv::Mat> CheckedMask(const std::string& mask_path,
                                   const std::vector<uint8_t>& bytes,
                                   const std::string& image_path,
                                   const std::string& image_name) {
  if (const std::optional<Size> header = HeaderSize(image_path)) {
    try {
      return DecodeImageMask(mask_path, bytes, header->first, header->second,
                             image_name);
    } catch (const InputError&) {
      // Decided below, on the decoded size.
    }
  }
  const std::optional<Size> size = DecodedSize(image_path);
  if (!size) return std::nullopt;
  return DecodeImageMask(mask_path, bytes, size->first, size->second,
                         image_name);
}

struct MaskCheck {
  std::string sha256;  // empty: no mask
  double masked_share = 0;
  std::string error;  // InputError text
};

}  // namespace

std::string ImageMasks::PathOf(const std::string& image_name) const {
  const auto it = path_by_image.find(image_name);
  return it == path_by_image.end() ? std::string() : it->second;
}

nlohmann::json ImageMasks::ToJson() const {
  double sum = 0;
  for (const auto& [name, share] : masked_share) sum += share;
  return {{"dir", dir},
          {"digest", digest},
          {"images_with_mask", masked_share.size()},
          {"images_without_mask", images_without_mask},
          {"masked_share_mean",
           masked_share.empty() ? 0.0 : sum / masked_share.size()},
          {"masked_share", masked_share}};
}

std::vector<std::string> WithoutMaskFiles(const std::vector<std::string>& paths,
                                          const std::string& mask_dir) {
  if (mask_dir.empty()) return paths;
  std::error_code error;
  const fs::path masks = fs::weakly_canonical(mask_dir, error);
  if (error) return paths;
  std::vector<std::string> kept;
  for (const std::string& path : paths) {
    const fs::path file = fs::weakly_canonical(path, error);
    const fs::path relative = file.lexically_relative(masks);
    const bool inside =
        !error && !relative.empty() && *relative.begin() != "..";
    if (!inside) kept.push_back(path);
  }
  return kept;
}

ImageMasks FindImageMasks(const std::string& mask_dir,
                          const std::string& image_dir,
                          const std::vector<std::string>& all_paths,
                          const std::vector<std::string>& mine, int threads) {
  ImageMasks masks;
  if (mask_dir.empty()) return masks;
  masks.dir = mask_dir;
  std::error_code error;
  if (!fs::is_directory(mask_dir, error)) {
    throw InputError(mask_dir + ": --masks: " +
                     (error ? "cannot read folder: " + error.message()
                            : std::string("not a folder")));
  }
  const std::set<std::string> checked(mine.begin(), mine.end());
  std::vector<MaskCheck> checks(all_paths.size());
  ParallelFor(all_paths.size(), threads, [&](size_t i) {
    const std::string name = ImageNameInFolder(image_dir, all_paths[i]);
    const std::string path = MaskPathFor(mask_dir, name);
    std::error_code missing;
    if (!fs::exists(path, missing)) return;  // used whole, as COLMAP
    MaskCheck& check = checks[i];
    try {
      const std::vector<uint8_t> bytes = ReadWholeFile(path, "a mask");
      check.sha256 = Sha256Hex(bytes);
      if (!checked.count(all_paths[i])) return;  // another shard's
      const std::optional<cv::Mat> keep =
          CheckedMask(path, bytes, all_paths[i], name);
      if (keep) check.masked_share = MaskedShare(*keep);
    } catch (const InputError& e) {
      check.error = e.what();
    }
  });
  std::string listing;  // "name\nsha256\n" of every mask, in name order
  for (size_t i = 0; i < all_paths.size(); ++i) {
    const MaskCheck& check = checks[i];
    if (!check.error.empty()) throw InputError(check.error);
    const std::string name = ImageNameInFolder(image_dir, all_paths[i]);
    const bool in_run = checked.count(all_paths[i]) > 0;
    if (check.sha256.empty()) {
      if (in_run) ++masks.images_without_mask;
      continue;
    }
    listing += name + "\n" + check.sha256 + "\n";
    if (in_run) {
      masks.path_by_image[name] = MaskPathFor(mask_dir, name);
      masks.masked_share[name] = check.masked_share;
    }
  }
  if (!listing.empty()) {
    masks.digest =
        Sha256Hex(std::vector<uint8_t>(listing.begin(), listing.end()));
  }
  return masks;
}

}  // namespace vantage
