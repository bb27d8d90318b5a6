# assimp is linked only as an independent reader of the PLY files we write;
# bzip2 to build compressed inputs (concatenated, corrupt) by hand.
vantage_add_test(io_tests
  SOURCES models/bal_io_test.cc ply/ply_io_test.cc
  LIBS vantage_io assimp::assimp BZip2::BZip2)

vantage_add_test(workspace_tests
  SOURCES workspace/workspace_database_test.cc workspace/workspace_lock_test.cc
          workspace/colmap_database_test.cc
  LIBS vantage_workspace SQLite::SQLite3)

# libexiv2 is not linked: the EXIF the tests need is written by hand.
vantage_add_test(image_reader_tests
  SOURCES images/image_reader_test.cc images/exif_gps_test.cc
  LIBS vantage_images opencv_imgcodecs opencv_imgproc)

# COLMAP text models and camera frusta. assimp reads the frusta PLYs as an
# independent reader; the COLMAP interop test runs `colmap` if installed.
vantage_add_test(colmap_model_tests
  SOURCES models/colmap_model_test.cc models/colmap_model_errors_test.cc
          models/colmap_binary_model_test.cc
          models/colmap_binary_model_reader_test.cc ply/camera_frusta_test.cc
  LIBS vantage_io vantage_datasets assimp::assimp)

# vantage export's files read back by assimp's importers (the exporter is
# assimp too: the importers are separate code); Blender, when installed,
# reads the glb as a second, independent reader.
vantage_add_test(scene_export_tests
  SOURCES export/scene_export_test.cc
  LIBS vantage_export vantage_io vantage_datasets assimp::assimp
       nlohmann_json::nlohmann_json)
target_compile_definitions(scene_export_tests PRIVATE
  VANTAGE_BLENDER_READER="${CMAKE_CURRENT_SOURCE_DIR}/export/blender_read_gltf.py")

# Videos: decoding synthetic ones written by OpenCV's FFmpeg writer, files
# that are no video, frames kept as PNG.
vantage_add_test(video_io_tests
  SOURCES video/video_reader_test.cc ../support/synthetic_video.cc
  LIBS vantage_video vantage_base Eigen3::Eigen opencv_imgcodecs
       opencv_imgproc opencv_videoio)
