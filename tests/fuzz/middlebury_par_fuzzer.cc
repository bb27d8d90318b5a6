// ReadMiddleburyPar on arbitrary bytes (one NAME_par.txt file), through
// ReadGroundTruth, which picks the reader by the name.
#include "datasets/ground_truth.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vantage::fuzz::ScratchFile(
      "temple_par.txt", vantage::fuzz::AsText(data, size));
  vantage::fuzz::ExpectOnlyInputErrors([&] { vantage::ReadGroundTruth(path); });
  return 0;
}
