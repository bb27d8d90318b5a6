// The three ways a run can fail that are not bugs, one exit code each
// (README: Exit codes); bugs are CHECKs instead.
//   InputError            2  a bad file or option (the user's input)
//   ReconstructionFailure 3  valid input, but no model could be made
//   IoError               4  the system refused (disk full, permission,
//                            read-only output, a failing disk)
// Each message is one line naming the file and the problem.
#pragma once

#include <stdexcept>
#include <string>

namespace vantage {

// A bad file or option; the CLI exits with code 2.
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

// Reading or writing failed for a reason of the system's, not of the
// data's: "PATH: cannot write: No space left on device". Deliberately not
// an InputError, so that code skipping bad inputs (an unreadable photo)
// never skips past a full disk; the CLI exits with code 4.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vantage
