# File formats: BAL problems (plain or bzip2), PLY clouds.
# PLY is read and written by ply_format.cc rather than assimp: assimp 5.2's
# binary PLY export corrupts vertex colours and its importer accepts
# truncated files (see ply_io.cc). The tests still use assimp's importer as
# an independent reader of what WritePly writes.
add_library(vantage_io
  bal_io.cc
  output_file.cc
  ply_format.cc
  ply_io.cc
  text_reader.cc)
target_include_directories(vantage_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_io PUBLIC vantage_model PRIVATE BZip2::BZip2)
