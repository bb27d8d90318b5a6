// ReadBal on arbitrary bytes: BAL text, and bzip2 (recognised by its magic,
// so the same harness reaches the decompressor and the text parser behind
// it).
#include "io/models/bal_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vantage::fuzz::ScratchFile(
      "problem.txt", vantage::fuzz::AsText(data, size));
  vantage::fuzz::ExpectOnlyInputErrors([&] { vantage::ReadBal(path); });
  return 0;
}
