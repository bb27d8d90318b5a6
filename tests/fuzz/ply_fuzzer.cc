// ReadPly on arbitrary bytes: ASCII and binary PLY of either byte order.
#include "io/ply/ply_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vantage::fuzz::ScratchFile(
      "cloud.ply", vantage::fuzz::AsText(data, size));
  vantage::fuzz::ExpectOnlyInputErrors([&] { vantage::ReadPly(path); });
  return 0;
}
