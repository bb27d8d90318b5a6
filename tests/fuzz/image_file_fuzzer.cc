// The checks made on a photo's bytes before OpenCV decodes it (JPEG marker
// walk and libjpeg's scan, PNG chunks and zlib stream) and EXIF through
// exiv2, on arbitrary bytes. Decoding the pixels is OpenCV's, not ours,
// and is not fuzzed here.
#include <vector>

#include "io/images/exif_reader.h"
#include "io/images/image_file_check.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  vantage::fuzz::ExpectOnlyInputErrors(
      [&] { vantage::CheckImageFile("photo.jpg", bytes); });
  // Documented never to throw: any exception is a finding.
  vantage::ReadExifFromMemory(data, size);
  return 0;
}
