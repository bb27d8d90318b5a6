// ScopedNoHugePages sets the process's THP-disable flag, which the kernel
// applies to every page fault while it is set, and puts the process's own
// setting back at the end (pipeline/base/huge_pages.h).
#include "pipeline/base/huge_pages.h"

#include <gtest/gtest.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace vantage {
namespace {

int ThpDisabled() { return prctl(PR_GET_THP_DISABLE, 0, 0, 0, 0); }

// The checks run in a child process, so that the rest of this binary
// keeps its pages; the child's exit code says which check failed.
int ChildChecks() {
  if (ThpDisabled() != 0) return 1;
  {
    const ScopedNoHugePages off;
    if (ThpDisabled() != 1) return 2;
    {
      const ScopedNoHugePages nested;
      if (ThpDisabled() != 1) return 3;
    }
    if (ThpDisabled() != 1) return 4;  // the outer one still holds
  }
  if (ThpDisabled() != 0) return 5;  // the process's own setting is back
  return 0;
}

TEST(HugePages, ScopedNoHugePagesSetsTheFlagAndPutsTheOldOneBack) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(ChildChecks());
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "check " << WEXITSTATUS(status) << " of ChildChecks failed";
}

}  // namespace
}  // namespace vantage
