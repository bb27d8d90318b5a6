// EXIF through libexiv2, from a file or from bytes already in memory (so
// ReadImage reads each file once).
#pragma once

#include <cstddef>
#include <cstdint>

#include "io/images/image_reader.h"

namespace vantage {

// As ReadExif, for the whole file's bytes; never throws.
ExifInfo ReadExifFromMemory(const uint8_t* data, size_t size);

}  // namespace vantage
