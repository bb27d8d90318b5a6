// Ceres' bundle_adjuster reads only plain-text BAL files: a .bz2 problem is
// decompressed once into a cache folder and reused while it is newer than
// the compressed file.
#pragma once

#include <string>

namespace vantage::bench {

// A plain-text copy of `problem`: the file itself unless its name ends in
// ".bz2", else `cache_dir`/NAME-HASH.txt (NAME without ".txt.bz2", HASH of
// the absolute path, so equal names in different folders do not collide).
// The copy is written to a temporary name and renamed. Throws InputError if
// `problem` cannot be read or is not valid bzip2, std::runtime_error if the
// cache cannot be written.
std::string PlainTextProblem(const std::string& problem,
                             const std::string& cache_dir);

// Decompresses bzip2 file `from` (every stream of it) into `to`. Throws as
// PlainTextProblem does.
void DecompressBzip2(const std::string& from, const std::string& to);

}  // namespace vantage::bench
