// Masks of photos, in COLMAP's convention (--ImageReader.mask_path): the
// mask of image NAME (its path in the image folder) is MASK_DIR/NAME.png,
// of the image's width and height, and its zero pixels are ignored (no
// feature is detected there); any other value keeps the pixel. Read as
// grey, as COLMAP reads them, so a colour or 16-bit mask works too.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vantage {

// MASK_DIR/NAME.png ("shoot2/IMG_1.JPG" -> "MASK_DIR/shoot2/IMG_1.JPG.png").
std::string MaskPathFor(const std::string& mask_dir,
                        const std::string& image_name);

// SHA-256 of the bytes as 64 hex digits (OpenSSL): what tells a changed
// mask from the same one.
std::string Sha256Hex(const std::vector<uint8_t>& bytes);

// Decodes a mask file's bytes as 8-bit: 255 where features may lie, 0
// where the mask is zero. Throws InputError "PATH: reason" for a file that
// is not a readable image, and "PATH: the mask is WxH px but its image
// IMAGE is W'xH' px" for one of another size than `width` x `height`.
cv::Mat DecodeImageMask(const std::string& path,
                        const std::vector<uint8_t>& bytes, int width,
                        int height, const std::string& image_name);

// ReadMaskFileBytes then DecodeImageMask.
cv::Mat ReadImageMask(const std::string& path, int width, int height,
                      const std::string& image_name);

// The fraction of pixels a decoded mask ignores (0: none, 1: all).
double MaskedShare(const cv::Mat& keep);

}  // namespace vantage
