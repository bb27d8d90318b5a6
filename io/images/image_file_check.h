// Structural checks on an image file's bytes before it is decoded. OpenCV's
// decoders accept a truncated JPEG (libjpeg only warns, on stderr, and the
// missing rows come back grey) and report a broken PNG only as an empty
// image, so the reader looks at the bytes itself to say what is wrong.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vantage {

enum class ImageFormat { kUnknown, kJpeg, kPng, kTiff };

// From the magic bytes: JPEG FF D8 FF, PNG 89 'PNG' 0D 0A 1A 0A, TIFF
// "II*\0" or "MM\0*".
ImageFormat SniffImageFormat(const std::vector<uint8_t>& bytes);

// Throws InputError "PATH: reason" if `bytes` (the whole file at `path`) is
// empty, not a JPEG/PNG/TIFF, or a JPEG or PNG whose data is truncated or
// corrupt. Returns the format otherwise. TIFF is checked by its magic only;
// libtiff reports damage itself, as an empty decode.
ImageFormat CheckImageFile(const std::string& path,
                           const std::vector<uint8_t>& bytes);

}  // namespace vantage
