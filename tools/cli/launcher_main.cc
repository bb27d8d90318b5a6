// `vantage`: the command users run. It only picks the program that serves
// the subcommand, sets malloc's huge pages for it (huge_pages.h) and
// executes it in its place, with the same arguments:
//   vantage ba ...   -> vantage-ba   (bundle adjustment alone; starts fast)
//   anything else    -> vantage-full (every subcommand)
// Both sit next to this file. Doing this here rather than by re-executing
// the full program spares one start of it (~0.14 s, ~160 shared libraries).
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "tools/cli/huge_pages.h"

namespace {

// The folder holding this executable, with a trailing '/'.
std::string OwnFolder() {
  char path[4096];
  const ssize_t n = readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (n <= 0) return "";
  path[n] = '\0';
  std::string s(path);
  return s.substr(0, s.rfind('/') + 1);
}

}  // namespace

int main(int argc, char** argv) {
  const bool ba = argc > 1 && std::strcmp(argv[1], "ba") == 0;
  const std::string target = OwnFolder() + (ba ? "vantage-ba" : "vantage-full");
  vantage::cli::RequestHugePageMalloc();
  execv(target.c_str(), argv);
  std::fprintf(stderr, "vantage: error: cannot start %s: %s\n", target.c_str(),
               std::strerror(errno));
  return 127;
}
