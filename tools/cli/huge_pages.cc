#include "tools/cli/huge_pages.h"

#include <cstdlib>
#include <string>

namespace vantage::cli {

void RequestHugePageMalloc() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  std::string value = tunables ? tunables : "";
  if (value.find("glibc.malloc.hugetlb") != std::string::npos) return;
  value = value.empty() ? "glibc.malloc.hugetlb=1"
                        : value + ":glibc.malloc.hugetlb=1";
  setenv("GLIBC_TUNABLES", value.c_str(), 1);
}

}  // namespace vantage::cli
