#include "io/atomic_write.h"

#include "io/output_file.h"

namespace vantage {

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  io_internal::OutputFile out(path,
                              io_internal::OutputFile::Compression::kNone);
  out.Write(contents);
  out.Commit();
}

}  // namespace vantage
