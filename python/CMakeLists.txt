# The Python module `aeroblocks` (pybind11 and numpy from Debian): build/python/aeroblocks/,
# a package holding __init__.py and the compiled _aeroblocks module. scripts/setup puts a .pth
# file naming build/python into the system Python's site-packages. Built only when pybind11
# and the Python development files are found.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  # The system Python (Debian's, with python3-numpy), not whatever python3 comes first on PATH.
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "aeroblocks: pybind11 not found, no Python module (Debian: pybind11-dev python3-dev)")
  return()
endif()

set(AEROBLOCKS_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "where the Python package is built")
pybind11_add_module(aeroblocks_python MODULE aeroblocks_module.cc)
set_target_properties(aeroblocks_python PROPERTIES OUTPUT_NAME _aeroblocks
  LIBRARY_OUTPUT_DIRECTORY ${AEROBLOCKS_PYTHON_DIR}/aeroblocks)
target_link_libraries(aeroblocks_python PRIVATE aeroblocks_blocks aeroblocks_runtime aeroblocks_analysis)
if(TARGET aeroblocks_hdf5)
  target_link_libraries(aeroblocks_python PRIVATE aeroblocks_hdf5)  # read_h5
endif()
add_custom_command(TARGET aeroblocks_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/aeroblocks/__init__.py
          ${AEROBLOCKS_PYTHON_DIR}/aeroblocks/__init__.py)
set(AEROBLOCKS_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "the Python the module is built for")
