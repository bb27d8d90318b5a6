#include "io/images/image_file_check.h"

// clang-format off
#include <cstdio>  // jpeglib.h needs FILE and size_t declared first
#include <jpeglib.h>
#include <jerror.h>
// clang-format on
#include <zlib.h>

#include <algorithm>
#include <csetjmp>
#include <cstdlib>
#include <initializer_list>

#include "pipeline/base/error.h"

namespace vantage {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& problem) {
  throw InputError(path + ": " + problem);
}

uint32_t ReadBigEndian32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) |
         (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

// Walks the chunk list to IEND, checking every chunk's CRC with zlib: libpng
// checks them too, but reports a failure only as an empty decode (and a line
// on stderr), and it takes a truncated file for a read error.
void CheckPng(const std::string& path, const std::vector<uint8_t>& bytes) {
  size_t pos = 8;  // after the signature
  while (true) {
    if (pos + 8 > bytes.size()) {
      Fail(path, "truncated PNG (the file ends before the IEND chunk)");
    }
    const uint32_t length = ReadBigEndian32(&bytes[pos]);
    const std::string type(reinterpret_cast<const char*>(&bytes[pos + 4]), 4);
    if (length > 0x7fffffffu) {
      Fail(path, "corrupt PNG data (bad length of chunk '" + type + "')");
    }
    if (pos + 12 + size_t{length} > bytes.size()) {
      Fail(path, "truncated PNG (the file ends inside chunk '" + type + "')");
    }
    const uint8_t* chunk = &bytes[pos + 4];  // type and data, as CRC'd
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), chunk, length + 4);
    if (crc != ReadBigEndian32(chunk + 4 + length)) {
      Fail(path, "corrupt PNG data (CRC mismatch in chunk '" + type + "')");
    }
    if (type == "IEND") return;  // bytes after IEND are ignored, as by libpng
    pos += 12 + size_t{length};
  }
}

// libjpeg error state. A warning about the data (libjpeg's "Corrupt JPEG
// data: ..." and "Premature end of JPEG file") is treated as an error and
// ends the decode, as a hard error does.
struct JpegErrors {
  jpeg_error_mgr manager;  // first, so libjpeg's pointer is ours too
  std::jmp_buf jump;
  int code = 0;
  char message[JMSG_LENGTH_MAX] = "";
};

[[noreturn]] void OnJpegError(j_common_ptr cinfo) {
  auto* errors = reinterpret_cast<JpegErrors*>(cinfo->err);
  errors->code = cinfo->err->msg_code;
  (*cinfo->err->format_message)(cinfo, errors->message);
  std::longjmp(errors->jump, 1);
}

// Warnings that say nothing about the pixels: an unknown JFIF revision or
// Adobe transform code, and a damaged ICC profile (ignored by OpenCV).
bool IsHarmlessJpegWarning(int code) {
  return code == JWRN_JFIF_MAJOR || code == JWRN_ADOBE_XFORM ||
         code == JWRN_BOGUS_ICC;
}

void OnJpegMessage(j_common_ptr cinfo, int level) {
  // level >= 0 is libjpeg's trace output, -1 a warning. Nothing is printed:
  // the reader's error message is the only report.
  if (level < 0 && !IsHarmlessJpegWarning(cinfo->err->msg_code)) {
    OnJpegError(cinfo);
  }
}

// The most pixels OpenCV's decoders accept: its OPENCV_IO_MAX_IMAGE_PIXELS
// (1 << 30 unless the environment says otherwise), read the way OpenCV
// reads it. A file declaring more can never be decoded, and checking it
// would cost what decoding it would: a progressive JPEG keeps every DCT
// coefficient of the image (2 bytes a sample), so a 200-byte header
// declaring 65,000 x 65,000 pixels made libjpeg reserve 25 GB.
uint64_t DecoderPixelLimit() {
  uint64_t limit = uint64_t{1} << 30;
  if (const char* text = std::getenv("OPENCV_IO_MAX_IMAGE_PIXELS")) {
    char* end = nullptr;
    const unsigned long long value = std::strtoull(text, &end, 10);
    if (end != text && *end == '\0' && value > 0) limit = value;
  }
  return limit;
}

// Decodes the whole entropy-coded stream at 1/8 scale (DC only, grey where
// possible: ~20 ms for a 3072x2048 photo) so that libjpeg sees every byte,
// and throws what it reports. JPEG has no checksum, so garbage that still
// forms valid Huffman codes cannot be detected by anyone.
void CheckJpeg(const std::string& path, const std::vector<uint8_t>& bytes) {
  jpeg_decompress_struct cinfo;
  JpegErrors errors;
  cinfo.err = jpeg_std_error(&errors.manager);
  errors.manager.error_exit = OnJpegError;
  errors.manager.emit_message = OnJpegMessage;
  if (setjmp(errors.jump) != 0) {
    jpeg_destroy_decompress(&cinfo);
    if (errors.code == JWRN_JPEG_EOF) {
      Fail(path, "truncated JPEG (the data ends before the end marker)");
    }
    std::string reason = errors.message;
    const std::string prefix = "Corrupt JPEG data: ";  // said already
    if (reason.compare(0, prefix.size(), prefix) == 0) {
      reason.erase(0, prefix.size());
    }
    Fail(path, "corrupt JPEG data (libjpeg: " + reason + ")");
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  const uint64_t pixels = uint64_t{cinfo.image_width} * cinfo.image_height;
  if (pixels > DecoderPixelLimit()) {
    const std::string size = std::to_string(cinfo.image_width) + " x " +
                             std::to_string(cinfo.image_height);
    jpeg_destroy_decompress(&cinfo);
    Fail(path, "image too large (" + size +
                   " pixels; the decoder takes at "
                   "most " +
                   std::to_string(DecoderPixelLimit()) +
                   ", OPENCV_IO_MAX_IMAGE_PIXELS)");
  }
  // Huffman coding spends at least one bit on every 8x8 block of every
  // component (its DC coefficient's code, in baseline and in a progressive
  // file's first DC scan), so a file with fewer bits than blocks cannot be
  // whole, whatever encoder wrote it; found before libjpeg reserves memory
  // for the blocks. Arithmetic coding can spend less, so it is left to the
  // decode below.
  if (!cinfo.arith_code) {
    uint64_t blocks = 0;
    for (int c = 0; c < cinfo.num_components; ++c) {
      blocks += uint64_t{cinfo.comp_info[c].width_in_blocks} *
                cinfo.comp_info[c].height_in_blocks;
    }
    if (8 * uint64_t{bytes.size()} < blocks) {
      const std::string size = std::to_string(cinfo.image_width) + " x " +
                               std::to_string(cinfo.image_height);
      jpeg_destroy_decompress(&cinfo);
      Fail(path, "truncated JPEG (" + std::to_string(bytes.size()) +
                     " bytes cannot hold the " + size +
                     " pixels it declares: every 8x8 block takes a bit)");
    }
  }
  cinfo.scale_num = 1;
  cinfo.scale_denom = 8;
  cinfo.dct_method = JDCT_IFAST;
  cinfo.do_fancy_upsampling = FALSE;
  if (cinfo.jpeg_color_space == JCS_YCbCr)
    cinfo.out_color_space = JCS_GRAYSCALE;
  jpeg_start_decompress(&cinfo);
  // From libjpeg's own pool, freed by jpeg_destroy_decompress: nothing
  // with a destructor may live across the longjmp.
  JSAMPARRAY row = (*cinfo.mem->alloc_sarray)(
      reinterpret_cast<j_common_ptr>(&cinfo), JPOOL_IMAGE,
      cinfo.output_width * cinfo.output_components, 1);
  while (cinfo.output_scanline < cinfo.output_height) {
    jpeg_read_scanlines(&cinfo, row, 1);
  }
  jpeg_finish_decompress(&cinfo);  // reads the markers up to EOI
  jpeg_destroy_decompress(&cinfo);
}

}  // namespace

ImageFormat SniffImageFormat(const std::vector<uint8_t>& bytes) {
  auto starts_with = [&bytes](std::initializer_list<uint8_t> magic) {
    return bytes.size() >= magic.size() &&
           std::equal(magic.begin(), magic.end(), bytes.begin());
  };
  if (starts_with({0xFF, 0xD8, 0xFF})) return ImageFormat::kJpeg;
  if (starts_with({0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A})) {
    return ImageFormat::kPng;
  }
  if (starts_with({'I', 'I', 42, 0}) || starts_with({'M', 'M', 0, 42})) {
    return ImageFormat::kTiff;
  }
  return ImageFormat::kUnknown;
}

ImageFormat CheckImageFile(const std::string& path,
                           const std::vector<uint8_t>& bytes) {
  if (bytes.empty()) Fail(path, "empty file (0 bytes)");
  const ImageFormat format = SniffImageFormat(bytes);
  switch (format) {
    case ImageFormat::kUnknown:
      Fail(path, "not an image (unrecognised format)");
    case ImageFormat::kJpeg:
      CheckJpeg(path, bytes);
      break;
    case ImageFormat::kPng:
      CheckPng(path, bytes);
      break;
    case ImageFormat::kTiff:
      break;
  }
  return format;
}

}  // namespace vantage
