#include "io/files/atomic_write.h"

#include "io/files/output_file.h"

namespace vantage {

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  io_internal::OutputFile out(path,
                              io_internal::OutputFile::Compression::kNone);
  out.Write(contents);
  out.Commit();
}

}  // namespace vantage
