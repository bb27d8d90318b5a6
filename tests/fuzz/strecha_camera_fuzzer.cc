// ReadStrechaCamera on arbitrary bytes (one NAME.camera ground-truth file).
#include "datasets/ground_truth.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vantage::fuzz::ScratchFile(
      "0000.jpg.camera", vantage::fuzz::AsText(data, size));
  vantage::fuzz::ExpectOnlyInputErrors(
      [&] { vantage::ReadStrechaCamera(path); });
  return 0;
}
