// Transparent huge pages for malloc, which must be asked for before a
// process starts (glibc reads its tunables once, at startup).
#pragma once

namespace vantage::cli {

// SIFT's image pyramids are buffers of hundreds of MB that glibc maps
// afresh for every image; the kernel then zero-fills them 4 KiB page by
// page, which on 3072x2048 photos costs more time than SIFT itself (about
// 5.5 s against 2 s per image measured here). With glibc.malloc.hugetlb=1,
// malloc asks for 2 MiB transparent huge pages for those mappings. This
// adds the tunable to GLIBC_TUNABLES (unless the user set it either way),
// for the programs this process executes next.
void RequestHugePageMalloc();

}  // namespace vantage::cli
