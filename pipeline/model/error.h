// Errors caused by the user's input (a bad file, a bad option). The library
// throws them with a message naming the file, the line and the problem; the
// CLI prints that one line and exits with code 2. Bugs are CHECKs instead.
#pragma once

#include <stdexcept>
#include <string>

namespace vantage {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The input was valid but no result could be made from it (for example no
// image pair to start a reconstruction from); the CLI exits with code 3.
class ReconstructionFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vantage
