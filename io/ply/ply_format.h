// The PLY container: header parsing and a record reader for the ascii,
// binary_little_endian and binary_big_endian bodies. Strict about structure
// (a truncated header or body is an error, never a silent zero), lenient
// about content (unknown elements and properties are skipped). Private to io/.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vantage::io_internal {

enum class PlyType {
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kFloat32,
  kFloat64
};
enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // of the value, or of each list item
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;  // of a list's length
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;

  // Index of the scalar property called `name`, or -1.
  int FindScalar(std::string_view name) const;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  size_t body_offset = 0;             // first byte after the "end_header" line
  std::vector<std::string> comments;  // text after "comment ", in order

  const PlyElement* Find(std::string_view name) const;
};

// Parses the header at the start of `data`. Throws InputError "PATH: ..." if
// the data is not PLY or the header is malformed or incomplete.
PlyHeader ParsePlyHeader(std::string_view data, const std::string& path);

// Bytes of one value of `type`; the size of a fixed record is their sum.
size_t PlyTypeSize(PlyType type);
// The value at `bytes`, stored in `type` and the given byte order.
double DecodePlyValue(const unsigned char* bytes, PlyType type,
                      bool big_endian);

// Reads the body record by record, elements in header order.
class PlyBodyReader {
 public:
  PlyBodyReader(std::string_view data, const PlyHeader& header,
                const std::string& path);

  // Reads record `index` of `element` (the next one in the file) and stores
  // each scalar property's value in `values[property index]`; list
  // properties are skipped and leave their slot untouched. Throws
  // InputError when the body ends early or, for ascii, holds a non-number.
  void ReadRecord(const PlyElement& element, uint64_t index, double* values);

  // For a binary body and an element of scalar properties only (fixed-size
  // records): the bytes of all its `element.count` records at once, which
  // are then skipped. Throws InputError naming the first incomplete record
  // if the body ends early. The fast path for large vertex lists.
  std::string_view TakeFixedRecords(const PlyElement& element,
                                    size_t record_size);

 private:
  double ReadBinary(PlyType type, const PlyElement& element, uint64_t index);
  double ReadAscii(const PlyElement& element, uint64_t index);
  [[noreturn]] void FailTruncated(const PlyElement& element,
                                  uint64_t index) const;

  std::string_view data_;
  const std::string& path_;
  PlyFormat format_;
  size_t pos_;
};

}  // namespace vantage::io_internal
