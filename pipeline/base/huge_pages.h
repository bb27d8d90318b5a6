// Transparent huge pages off while a stage that loses by them runs.
#pragma once

#include <sys/prctl.h>

namespace vantage {

// The `vantage` launcher asks malloc for huge pages (tools/cli/huge_pages.h)
// because SIFT's pyramids, hundreds of MB mapped afresh per image, then
// cost a fraction of their 4 KiB zero-filling. The mapper's memory is the
// opposite case: long-lived and grown in small steps, and with THP defrag
// set to "madvise" (as on the machines measured here) every huge page
// malloc asks for may first make the kernel compact memory, the more so
// the longer the machine has run. Measured with and without them in
// interleaved runs (2 cores, the same models each time): the synthetic
// street of 3,000 images maps in 0.72-0.90x the time without them (four
// pairs), bonsai's 292 in 0.89-1.09x with the global mapper (four) and
// 0.90x with the incremental one (one).
//
// While an object lives, the process's THP-disable flag is set
// (PR_SET_THP_DISABLE, Linux 3.15 on): it holds for every page fault,
// whatever malloc asked for. The flag the process had is put back at the
// end, so that a program calling the pipeline (the Python module) keeps
// its own setting. A kernel without the flag refuses the calls and
// nothing changes.
class ScopedNoHugePages {
 public:
  ScopedNoHugePages() : before_(prctl(PR_GET_THP_DISABLE, 0, 0, 0, 0)) {
    prctl(PR_SET_THP_DISABLE, 1, 0, 0, 0);
  }
  ~ScopedNoHugePages() {
    if (before_ >= 0) prctl(PR_SET_THP_DISABLE, before_, 0, 0, 0);
  }
  ScopedNoHugePages(const ScopedNoHugePages&) = delete;
  ScopedNoHugePages& operator=(const ScopedNoHugePages&) = delete;

 private:
  int before_;  // -1 where the kernel has no such flag
};

}  // namespace vantage
