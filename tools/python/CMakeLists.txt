# `import vantage`: the library as a Python module (pybind11), the same
# calls the CLI makes, built against Debian's python3 and installed where
# that python finds it. Left out when pybind11 or the Python headers are
# missing, and under the sanitizers (a Python process cannot load an
# ASan-instrumented module without preloading the ASan runtime).
if(VANTAGE_SANITIZE OR VANTAGE_FUZZ)
  return()
endif()

# Debian's python3, not whatever `python3` is first on PATH (a pyenv
# interpreter has neither numpy nor Debian's pybind11): the module's ABI
# tag must be the one of the python that imports it.
set(VANTAGE_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Python the module is built for and its tests run with")
set(Python_EXECUTABLE ${VANTAGE_PYTHON})
find_package(Python 3.7 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  # Debian's python3-pybind11 and pybind11-dev install their config here.
  find_package(pybind11 2.6 CONFIG QUIET HINTS
    /usr/lib/cmake/pybind11
    /usr/lib/python3/dist-packages/pybind11/share/cmake/pybind11)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "vantage Python module: not built (needs ${VANTAGE_PYTHON}, "
                 "python3-dev and pybind11-dev)")
  return()
endif()
set(VANTAGE_PYTHON_MODULE_DIR ${CMAKE_BINARY_DIR}/python)

# A plain MODULE library with pybind11's extension settings (suffix
# .cpython-311-x86_64-linux-gnu.so, hidden symbols), so that the target is
# named like the others (the CLI owns the name `vantage`).
add_library(vantage_python MODULE
  vantage_module.cc
  python_errors.cc
  json_to_python.cc
  progress_lines.cc
  reconstruct_binding.cc
  reconstruction_binding.cc
  bundle_adjust_binding.cc
  inspect_binding.cc)
target_include_directories(vantage_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_python PRIVATE
  vantage_cli vantage_stages vantage_ba vantage_inspect
  vantage_render vantage_io vantage_model vantage_base
  nlohmann_json::nlohmann_json pybind11::module)
pybind11_extension(vantage_python)
target_compile_definitions(vantage_python PRIVATE
  VANTAGE_VERSION="${PROJECT_VERSION}")
set_target_properties(vantage_python PROPERTIES
  OUTPUT_NAME vantage
  LIBRARY_OUTPUT_DIRECTORY ${VANTAGE_PYTHON_MODULE_DIR})

# `cmake --install build [--prefix P]`: P/lib/python3.X/dist-packages, on
# Debian's sys.path for P = /usr/local (the default) and P = /usr (the .deb).
set(VANTAGE_PYTHON_INSTALL_DIR
    lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
    CACHE STRING "Where `cmake --install` puts the module, under the prefix")
install(TARGETS vantage_python LIBRARY DESTINATION ${VANTAGE_PYTHON_INSTALL_DIR})
