# `vantage export`: points and camera frusta as glb, gltf, obj, ply and stl,
# every format written by assimp 5.2.
add_library(vantage_export
  assimp_scene.cc
  scene_export.cc)
target_include_directories(vantage_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_export
  PUBLIC vantage_model vantage_base Eigen3::Eigen
  PRIVATE vantage_io assimp::assimp)
