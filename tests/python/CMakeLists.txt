# The `vantage` Python module's tests (pytest), run by ctest like the rest
# with Debian's python3 and the module from this build folder. The
# embedded sample is reconstructed once for all of them (~10 s).
if(NOT TARGET vantage_python)
  return()  # not built (tools/python/CMakeLists.txt says why)
endif()
add_test(NAME python_module
  COMMAND ${VANTAGE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py)
set_tests_properties(python_module PROPERTIES
  ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:vantage_python>;PYTHONDONTWRITEBYTECODE=1;VANTAGE_BINARY=$<TARGET_FILE:vantage>;VANTAGE_SOURCE_DIR=${PROJECT_SOURCE_DIR};VANTAGE_SHARED_DATASETS=${VANTAGE_SHARED_DATASETS}"
  SKIP_RETURN_CODE 77
  TIMEOUT 300)
