cmake_minimum_required(VERSION 3.16)
project(Vantage VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VANTAGE_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)
if(VANTAGE_NATIVE)
  add_compile_options(-march=native)
endif()
add_compile_options(-Wall -Wextra)
# The Python module (tools/python) links our static libraries into a shared
# object, which needs position-independent code in all of them (Debian's
# compilers already build PIE executables; what -fPIC adds is the
# thread_local access model of a shared object).
# -fno-semantic-interposition keeps the inlining PIE allows: nothing of
# ours is interposed at load time.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)

# Hardening builds, each in its own build folder (tools/test --sanitize,
# tools/fuzz). VANTAGE_SANITIZE: AddressSanitizer and UndefinedBehavior-
# Sanitizer on everything, any report fatal, so a test that triggers one
# fails. VANTAGE_FUZZ (clang only): the same plus libFuzzer's coverage
# instrumentation; tests/fuzz then builds libFuzzer harnesses.
option(VANTAGE_SANITIZE "Build with ASan and UBSan" OFF)
option(VANTAGE_FUZZ "Build the libFuzzer harnesses (clang)" OFF)
if(VANTAGE_SANITIZE OR VANTAGE_FUZZ)
  set(VANTAGE_SANITIZER_FLAGS -fsanitize=address,undefined
      -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${VANTAGE_SANITIZER_FLAGS})
  add_link_options(${VANTAGE_SANITIZER_FLAGS})
endif()
if(VANTAGE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VANTAGE_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(PROJ REQUIRED CONFIG)  # libproj-dev: geodetic frames, CRSs
find_package(assimp REQUIRED)
find_package(BZip2 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)  # faiss' static library needs it
find_package(faiss REQUIRED)
# METIS (libmetis-dev) ships no CMake or pkg-config file.
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc features2d calib3d flann
  video videoio)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EXIV2 REQUIRED IMPORTED_TARGET exiv2)
find_package(SQLite3 REQUIRED)

# Where tests and benchmarks look for the real datasets (read-only, optional).
set(VANTAGE_SHARED_DATASETS "${CMAKE_SOURCE_DIR}/../shared/datasets"
    CACHE PATH "Folder of the shared real datasets")

add_subdirectory(pipeline)
add_subdirectory(features)
add_subdirectory(ba)
add_subdirectory(io)
add_subdirectory(datasets)
add_subdirectory(tools)

# `cpack` in the build folder: a .deb of what `cmake --install` installs
# (the three programs in /usr/bin, the plot script in /usr/share/vantage),
# its Depends computed from the binaries by dpkg-shlibdeps, so it installs
# on a Debian 12 machine with `apt-get install ./vantage_*.deb`.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME vantage)
set(CPACK_PACKAGE_CONTACT "Vantage developers <vantage@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Offline structure-from-motion: camera poses and a sparse point cloud from photos")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
include(CPack)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
