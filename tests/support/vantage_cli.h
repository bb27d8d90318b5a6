// Running the built `vantage` binary from a test, as a user would: its exit
// code and output, scratch folders, and intrinsics read from a K.txt.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/temp_dir.h"

namespace vantage::testing {

struct CommandRun {
  int exit_code;
  std::string output;  // stdout and stderr
};

inline CommandRun RunVantage(const std::string& args) {
  const std::string cmd = std::string(VANTAGE_BINARY) + " " + args + " 2>&1";
  CommandRun run{-1, ""};
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return run;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe)) run.output += buffer;
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// "fx,fy,cx,cy" from a row-major 3x3 K.txt, for --intrinsics; each value
// times the scale of its axis.
inline std::string IntrinsicsFromK(const std::string& k_txt, double scale_x = 1,
                                   double scale_y = 1) {
  std::ifstream in(k_txt);
  double k[9];
  for (double& v : k) in >> v;
  std::ostringstream s;
  s.precision(17);
  s << k[0] * scale_x << "," << k[4] * scale_y << "," << k[2] * scale_x << ","
    << k[5] * scale_y;
  return s.str();
}

}  // namespace vantage::testing
