// ReadColmapText on arbitrary bytes. A model is three files, so the input
// is cut into cameras.txt, images.txt and points3D.txt at the first two
// lines that read "%%" (a seed is the three files joined that way); a part
// that is missing is an empty file.
#include <array>
#include <string_view>

#include "io/models/colmap_model.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

std::array<std::string_view, 3> SplitModel(std::string_view input) {
  std::array<std::string_view, 3> parts;
  for (size_t i = 0; i < 2; ++i) {
    const size_t cut = input.find("\n%%\n");
    if (cut == std::string_view::npos) break;
    parts[i] = input.substr(0, cut + 1);
    input.remove_prefix(cut + 4);
  }
  size_t next = 0;
  while (next < 2 && !parts[next].empty()) ++next;
  parts[next] = input;
  return parts;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto parts = SplitModel(vantage::fuzz::AsText(data, size));
  vantage::fuzz::ScratchFile("cameras.txt", parts[0]);
  vantage::fuzz::ScratchFile("images.txt", parts[1]);
  vantage::fuzz::ScratchFile("points3D.txt", parts[2]);
  const std::string dir = vantage::fuzz::ScratchDir().string();
  vantage::fuzz::ExpectOnlyInputErrors([&] { vantage::ReadColmapText(dir); });
  return 0;
}
