#include "io/ply/ply_format.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>

#include "io/files/quote.h"
#include "pipeline/base/error.h"

namespace vantage::io_internal {
namespace {

bool IsBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' ||
         c == '\f';
}

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

std::optional<PlyType> TypeFromName(std::string_view name) {
  struct Entry {
    const char* name;
    PlyType type;
  };
  // Both the original names and the sized aliases are in use.
  static const Entry kTypes[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},
      {"uchar", PlyType::kUInt8},    {"uint8", PlyType::kUInt8},
      {"short", PlyType::kInt16},    {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUInt16},  {"uint16", PlyType::kUInt16},
      {"int", PlyType::kInt32},      {"int32", PlyType::kInt32},
      {"uint", PlyType::kUInt32},    {"uint32", PlyType::kUInt32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32},
      {"double", PlyType::kFloat64}, {"float64", PlyType::kFloat64},
  };
  for (const Entry& entry : kTypes) {
    if (name == entry.name) return entry.type;
  }
  return std::nullopt;
}

}  // namespace

size_t PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUInt8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUInt16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

namespace {

size_t TypeSize(PlyType type) { return PlyTypeSize(type); }

[[noreturn]] void Fail(const std::string& path, const std::string& problem) {
  throw InputError(path + ": " + problem);
}

[[noreturn]] void FailLine(const std::string& path, std::string_view line) {
  Fail(path, "bad PLY header line " + QuoteForMessage(line));
}

}  // namespace

int PlyElement::FindScalar(std::string_view property) const {
  for (size_t i = 0; i < properties.size(); ++i) {
    if (!properties[i].is_list && properties[i].name == property) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

const PlyElement* PlyHeader::Find(std::string_view name) const {
  for (const PlyElement& element : elements) {
    if (element.name == name) return &element;
  }
  return nullptr;
}

PlyHeader ParsePlyHeader(std::string_view data, const std::string& path) {
  PlyHeader header;
  bool has_format = false;
  size_t pos = 0;
  for (int line_number = 1;; ++line_number) {
    if (pos >= data.size()) {
      if (line_number == 1) Fail(path, "empty file, not a PLY file");
      Fail(path, "truncated PLY header (no end_header line)");
    }
    size_t stop = data.find('\n', pos);
    const bool unterminated = stop == std::string_view::npos;
    if (unterminated) stop = data.size();
    std::string_view line = data.substr(pos, stop - pos);
    pos = stop + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    // A header cut mid-line must not be mistaken for a malformed line; only
    // "end_header" may lack its newline (then the body is empty).
    if (unterminated && line_number > 1 && line != "end_header") {
      Fail(path, "truncated PLY header (no end_header line)");
    }

    if (line_number == 1) {
      if (line != "ply") {
        Fail(path, "not a PLY file (the first line is not 'ply')");
      }
      continue;
    }
    const std::vector<std::string_view> words = SplitWords(line);
    if (words.empty()) continue;
    const std::string_view keyword = words[0];
    if (keyword == "comment") {
      const size_t text = line.find_first_not_of(" \t", 7);
      header.comments.emplace_back(text == std::string_view::npos
                                       ? std::string_view()
                                       : line.substr(text));
      continue;
    }
    if (keyword == "obj_info") continue;
    if (keyword == "end_header") {
      if (!has_format) Fail(path, "PLY header has no format line");
      for (const PlyElement& element : header.elements) {
        // Records of no properties take no bytes: any count would "fit",
        // and walking 10^18 empty records hangs the reader (found by
        // fuzzing, tests/fuzz/corpus/ply).
        if (element.count > 0 && element.properties.empty()) {
          Fail(path, "PLY element " + QuoteForMessage(element.name) + " has " +
                         std::to_string(element.count) +
                         " records but no properties");
        }
      }
      header.body_offset = std::min(pos, data.size());
      return header;
    }
    if (keyword == "format") {
      if (words.size() != 3) FailLine(path, line);
      if (words[1] == "ascii") {
        header.format = PlyFormat::kAscii;
      } else if (words[1] == "binary_little_endian") {
        header.format = PlyFormat::kBinaryLittleEndian;
      } else if (words[1] == "binary_big_endian") {
        header.format = PlyFormat::kBinaryBigEndian;
      } else {
        Fail(path, "unsupported PLY format " + QuoteForMessage(words[1]));
      }
      has_format = true;
    } else if (keyword == "element") {
      if (words.size() != 3) FailLine(path, line);
      PlyElement element;
      element.name = std::string(words[1]);
      const char* end = words[2].data() + words[2].size();
      const auto [ptr, ec] =
          std::from_chars(words[2].data(), end, element.count);
      if (ec != std::errc() || ptr != end) FailLine(path, line);
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) FailLine(path, line);
      PlyProperty property;
      std::optional<PlyType> type;
      if (words.size() == 5 && words[1] == "list") {
        const std::optional<PlyType> count_type = TypeFromName(words[2]);
        type = TypeFromName(words[3]);
        if (!count_type || !type) FailLine(path, line);
        property.is_list = true;
        property.count_type = *count_type;
        property.name = std::string(words[4]);
      } else if (words.size() == 3) {
        type = TypeFromName(words[1]);
        if (!type) FailLine(path, line);
        property.name = std::string(words[2]);
      } else {
        FailLine(path, line);
      }
      property.type = *type;
      header.elements.back().properties.push_back(std::move(property));
    } else {
      FailLine(path, line);
    }
  }
}

PlyBodyReader::PlyBodyReader(std::string_view data, const PlyHeader& header,
                             const std::string& path)
    : data_(data),
      path_(path),
      format_(header.format),
      pos_(header.body_offset) {}

void PlyBodyReader::ReadRecord(const PlyElement& element, uint64_t index,
                               double* values) {
  const bool ascii = format_ == PlyFormat::kAscii;
  for (size_t p = 0; p < element.properties.size(); ++p) {
    const PlyProperty& property = element.properties[p];
    if (!property.is_list) {
      values[p] = ascii ? ReadAscii(element, index)
                        : ReadBinary(property.type, element, index);
      continue;
    }
    const double length = ascii
                              ? ReadAscii(element, index)
                              : ReadBinary(property.count_type, element, index);
    if (!(length >= 0) || length != std::floor(length)) {
      throw InputError(path_ + ": bad list length in PLY element '" +
                       element.name + "' record " + std::to_string(index));
    }
    // Every item takes at least a byte: a longer list cannot be complete
    // (and the check keeps the conversion below in range).
    if (length > static_cast<double>(data_.size() - pos_)) {
      FailTruncated(element, index);
    }
    const uint64_t count = static_cast<uint64_t>(length);
    if (ascii) {
      for (uint64_t i = 0; i < count; ++i) ReadAscii(element, index);
    } else {
      const uint64_t bytes = count * TypeSize(property.type);
      if (bytes > data_.size() - pos_) FailTruncated(element, index);
      pos_ += bytes;
    }
  }
}

double PlyBodyReader::ReadBinary(PlyType type, const PlyElement& element,
                                 uint64_t index) {
  const size_t size = TypeSize(type);
  if (size > data_.size() - pos_) FailTruncated(element, index);
  const auto* bytes =
      reinterpret_cast<const unsigned char*>(data_.data() + pos_);
  pos_ += size;
  return DecodePlyValue(bytes, type, format_ == PlyFormat::kBinaryBigEndian);
}

std::string_view PlyBodyReader::TakeFixedRecords(const PlyElement& element,
                                                 size_t record_size) {
  const size_t available = data_.size() - pos_;
  if (record_size == 0 || available / record_size < element.count) {
    FailTruncated(element, record_size ? available / record_size : 0);
  }
  const size_t bytes = static_cast<size_t>(element.count) * record_size;
  const std::string_view records = data_.substr(pos_, bytes);
  pos_ += bytes;
  return records;
}

double DecodePlyValue(const unsigned char* bytes, PlyType type,
                      bool big_endian) {
  const size_t size = TypeSize(type);
  // Assembling the value byte by byte makes the host's byte order irrelevant.
  uint64_t bits = 0;
  for (size_t i = 0; i < size; ++i) {
    const size_t k = big_endian ? i : size - 1 - i;
    bits = (bits << 8) | bytes[k];
  }
  switch (type) {
    case PlyType::kInt8:
      return static_cast<int8_t>(bits);
    case PlyType::kUInt8:
      return static_cast<uint8_t>(bits);
    case PlyType::kInt16:
      return static_cast<int16_t>(bits);
    case PlyType::kUInt16:
      return static_cast<uint16_t>(bits);
    case PlyType::kInt32:
      return static_cast<int32_t>(bits);
    case PlyType::kUInt32:
      return static_cast<uint32_t>(bits);
    case PlyType::kFloat32: {
      const uint32_t word = static_cast<uint32_t>(bits);
      float value;
      std::memcpy(&value, &word, sizeof(value));
      return value;
    }
    case PlyType::kFloat64: {
      double value;
      std::memcpy(&value, &bits, sizeof(value));
      return value;
    }
  }
  return 0;
}

double PlyBodyReader::ReadAscii(const PlyElement& element, uint64_t index) {
  while (pos_ < data_.size() && IsBlank(data_[pos_])) ++pos_;
  if (pos_ == data_.size()) FailTruncated(element, index);
  const size_t start = pos_;
  while (pos_ < data_.size() && !IsBlank(data_[pos_])) ++pos_;
  const std::string_view token = data_.substr(start, pos_ - start);
  double value = 0;
  const auto [ptr, ec] =
      std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || ptr != token.data() + token.size()) {
    throw InputError(path_ + ": bad number " + QuoteForMessage(token) +
                     " in PLY element '" + element.name + "' record " +
                     std::to_string(index));
  }
  return value;
}

void PlyBodyReader::FailTruncated(const PlyElement& element,
                                  uint64_t index) const {
  throw InputError(path_ + ": truncated PLY data: the file ends in element '" +
                   element.name + "' record " + std::to_string(index) + " of " +
                   std::to_string(element.count));
}

}  // namespace vantage::io_internal
