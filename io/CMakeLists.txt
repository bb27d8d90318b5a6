# File formats. PLY is read and written by ply/ply_format.cc rather than
# assimp: assimp 5.2's binary PLY export corrupts vertex colours and its
# importer accepts truncated files (see ply/ply_io.cc). The tests still use
# assimp's importer as an independent reader of what WritePly writes.

# Files that appear complete or not at all, text and bzip2 token readers
# (files/); PLY clouds, frusta and meshes (ply/); whole reconstructions as
# COLMAP text and binary models and BAL problems (models/).
add_library(vantage_io
  files/atomic_write.cc
  files/output_file.cc
  files/staged_output_folder.cc
  files/text_reader.cc
  ply/camera_frusta.cc
  ply/ply_format.cc
  ply/ply_io.cc
  ply/ply_mesh.cc
  models/bal_io.cc
  models/colmap_binary_model.cc
  models/colmap_binary_model_reader.cc
  models/colmap_model.cc
  models/colmap_model_folder.cc
  models/colmap_model_parts.cc
  models/colmap_model_reader.cc)
target_include_directories(vantage_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_io PUBLIC vantage_model vantage_base
  PRIVATE BZip2::BZip2)

# Photos (images/): pixels through OpenCV, EXIF through exiv2; libjpeg and
# zlib (both already under OpenCV) check JPEG and PNG data before it is
# decoded, since OpenCV's decoders accept truncated JPEGs and say nothing
# about bad PNGs. A target of its own, so that what needs no photo (`vantage
# ba`, the BAL and PLY readers) does not load OpenCV's codecs.
# OpenSSL's SHA-256 names a mask's contents (images/image_mask.h), so a
# resumed run tells a changed mask from the same one.
find_package(JPEG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(vantage_images
  images/exif_reader.cc
  images/image_file_check.cc
  images/image_mask.cc
  images/image_reader.cc)
target_include_directories(vantage_images PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_images
  PUBLIC vantage_base opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc PkgConfig::EXIV2 JPEG::JPEG
          ZLIB::ZLIB OpenSSL::Crypto)

# Videos (video/): frames decoded in order with their time stamps by
# OpenCV's FFmpeg backend, and frames kept as PNG files. A target of its
# own, so that only what reads videos loads OpenCV's videoio (and FFmpeg).
add_library(vantage_video
  video/frame_writer.cc
  video/video_reader.cc)
target_include_directories(vantage_video PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_video
  PUBLIC vantage_base opencv_core
  PRIVATE vantage_io opencv_videoio opencv_imgcodecs opencv_imgproc)

# The resumable workspace (workspace/): database.db (SQLite) and report.json;
# COLMAP 3.8's database.db read and written (colmap_database*.cc).
add_library(vantage_workspace
  workspace/colmap_database.cc
  workspace/colmap_database_reader.cc
  workspace/colmap_database_writer.cc
  workspace/sqlite_database.cc
  workspace/workspace_blobs.cc
  workspace/workspace_database.cc
  workspace/workspace_report.cc
  workspace/workspace_retrieval_tables.cc
  workspace/workspace_selection_table.cc
  workspace/workspace_lock.cc
  workspace/workspace_tables.cc)
target_include_directories(vantage_workspace PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_workspace
  PUBLIC vantage_model vantage_base nlohmann_json::nlohmann_json
  PRIVATE vantage_io SQLite::SQLite3)
target_compile_definitions(vantage_workspace PRIVATE
  VANTAGE_VERSION="${PROJECT_VERSION}")

# Scenes for other programs through assimp (vantage export).
add_subdirectory(export)
