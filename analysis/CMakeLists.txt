# Linear analysis of diagrams: linearization, eigenvalue root tracking versus a parameter
# (flutter), and the genetic-algorithm design of PI gains (with pagmo2 when it is found).
file(GLOB AEROBLOCKS_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(aeroblocks_analysis STATIC ${AEROBLOCKS_ANALYSIS_SOURCES})
target_include_directories(aeroblocks_analysis PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(aeroblocks_analysis PUBLIC aeroblocks_runtime Threads::Threads)
# The genetic algorithm is a module opened on first use (genetic_algorithm.h), so that only
# `aeroblocks design` loads pagmo: its static initializers cost ~60 ms per process start.
if(pagmo_FOUND)
  add_library(aeroblocks_pagmo_ga MODULE pagmo_ga/pagmo_ga.cc)
  target_include_directories(aeroblocks_pagmo_ga PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(aeroblocks_pagmo_ga PRIVATE Pagmo::pagmo Threads::Threads)
  set_target_properties(aeroblocks_pagmo_ga PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AEROBLOCKS_MODULE_DIR})
  # Whatever links the analysis library gets the module built first.
  add_dependencies(aeroblocks_analysis aeroblocks_pagmo_ga)
endif()
