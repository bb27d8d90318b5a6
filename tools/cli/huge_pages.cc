#include "tools/cli/huge_pages.h"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace vantage::cli {

void ReexecWithHugePagesIfNeeded(char** argv) {
  constexpr const char* kGuard = "VANTAGE_REEXECUTED";
  if (std::getenv(kGuard) != nullptr) return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  std::string value = tunables ? tunables : "";
  if (value.find("glibc.malloc.hugetlb") != std::string::npos) return;
  value = value.empty() ? "glibc.malloc.hugetlb=1"
                        : value + ":glibc.malloc.hugetlb=1";
  setenv("GLIBC_TUNABLES", value.c_str(), 1);
  setenv(kGuard, "1", 1);
  execv("/proc/self/exe", argv);
  // Only reached if exec failed: carry on as we are.
}

}  // namespace vantage::cli
