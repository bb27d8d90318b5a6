// Reading photos: pixels through OpenCV (JPEG, PNG, TIFF; 8 or 16 bit, grey
// or colour) and EXIF through libexiv2. Images are used as stored: the EXIF
// orientation is recorded, never applied.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vantage {

struct ExifInfo {
  bool present = false;        // any EXIF block found
  std::string make;            // Exif.Image.Make, trimmed
  std::string model;           // Exif.Image.Model, trimmed
  double focal_length_mm = 0;  // Exif.Photo.FocalLength, 0 if absent
  double focal_length_35mm =
      0;                // Exif.Photo.FocalLengthIn35mmFilm, 0 if absent
  int orientation = 1;  // Exif.Image.Orientation (1 = as stored)
  // The pixel size in the file's header (0 if unknown): known without
  // decoding, for decisions over a whole folder.
  int header_width = 0;
  int header_height = 0;
  // Where and when (candidate pairs for matching, never a veto): GPS
  // latitude/longitude in degrees (north/east positive) and altitude in
  // metres above sea level, and Exif.Photo.DateTimeOriginal as seconds
  // since 1970 read as UTC (the camera's clock; only differences matter),
  // with SubSecTimeOriginal when present.
  bool has_gps = false;
  double gps_latitude_deg = 0;
  double gps_longitude_deg = 0;
  bool has_gps_altitude = false;
  double gps_altitude_m = 0;
  bool has_capture_time = false;
  double capture_time_s = 0;

  // Whether it says anything about the camera: a make, a model or a focal
  // length.
  bool NamesCamera() const {
    return !make.empty() || !model.empty() || focal_length_mm > 0 ||
           focal_length_35mm > 0;
  }
};

struct ImageInfo {
  std::string path;  // as given
  std::string name;  // file name relative to the image folder
  int width = 0;
  int height = 0;
  int channels = 0;   // 1 grey, 3 colour (alpha dropped)
  int bit_depth = 8;  // 8 or 16 as stored
  ExifInfo exif;
};

// Image files under `dir`, subfolders included, with a .jpg/.jpeg/.png/
// .tif/.tiff suffix in any case, sorted by their name in the folder
// (ImageNameInFolder). Hidden folders and folders Vantage wrote (an output
// folder: report.json and sparse/; a workspace: database.db) are skipped.
// Throws InputError if `dir` is not a readable folder.
std::vector<std::string> ListImageFiles(const std::string& dir);

// The whole file (an image, a mask: `what`, for the message); throws
// InputError "PATH: reason" if it is a folder or cannot be read.
std::vector<uint8_t> ReadWholeFile(const std::string& path,
                                   const std::string& what);

// Whether ListImageFiles would list `path`: a .jpg/.jpeg/.png/.tif/.tiff
// suffix in any case.
bool HasImageFileSuffix(const std::string& path);

// An image's name: its path relative to the image folder with '/'
// separators ("shoot2/IMG_0001.JPG"), as COLMAP names images; the file
// name alone for a path outside the folder.
std::string ImageNameInFolder(const std::string& dir, const std::string& path);

// Decodes `path` as 8-bit BGR (16-bit images scaled to 8 bit, grey kept as
// one channel) and fills `info`. Throws InputError "PATH: reason" for a
// zero-size, truncated, corrupt or non-image file.
cv::Mat ReadImage(const std::string& path, ImageInfo* info);

// EXIF only, without decoding the pixels; never throws (absent -> present
// = false).
ExifInfo ReadExif(const std::string& path);

}  // namespace vantage
