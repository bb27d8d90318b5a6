# File formats: BAL problems (plain or bzip2), PLY clouds, photos.
# PLY is read and written by ply_format.cc rather than assimp: assimp 5.2's
# binary PLY export corrupts vertex colours and its importer accepts
# truncated files (see ply_io.cc). The tests still use assimp's importer as
# an independent reader of what WritePly writes.
add_library(vantage_io
  atomic_write.cc
  bal_io.cc
  camera_frusta.cc
  colmap_binary_model.cc
  colmap_model.cc
  colmap_model_folder.cc
  colmap_model_parts.cc
  colmap_model_reader.cc
  exif_reader.cc
  image_file_check.cc
  image_reader.cc
  output_file.cc
  ply_format.cc
  ply_io.cc
  ply_mesh.cc
  text_reader.cc)
target_include_directories(vantage_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_io PUBLIC vantage_model PRIVATE BZip2::BZip2)

# Photos: pixels through OpenCV, EXIF through exiv2; libjpeg and zlib (both
# already under OpenCV) check JPEG and PNG data before it is decoded, since
# OpenCV's decoders accept truncated JPEGs and say nothing about bad PNGs.
find_package(JPEG REQUIRED)
find_package(ZLIB REQUIRED)
target_link_libraries(vantage_io
  PUBLIC opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc PkgConfig::EXIV2 JPEG::JPEG
          ZLIB::ZLIB)

# The resumable workspace: database.db (SQLite) and report.json.
add_library(vantage_workspace
  sqlite_database.cc
  workspace_blobs.cc
  workspace_database.cc
  workspace_report.cc
  workspace_retrieval_tables.cc
  workspace_lock.cc
  workspace_tables.cc)
target_include_directories(vantage_workspace PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_workspace
  PUBLIC vantage_model nlohmann_json::nlohmann_json
  PRIVATE vantage_io SQLite::SQLite3)
target_compile_definitions(vantage_workspace PRIVATE
  VANTAGE_VERSION="${PROJECT_VERSION}")

# Scenes for other programs through assimp (vantage export).
add_subdirectory(export)
