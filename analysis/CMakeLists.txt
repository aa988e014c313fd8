# Linear analysis of diagrams: linearization, eigenvalue root tracking versus a parameter
# (flutter), and the genetic-algorithm design of PI gains (with pagmo2 when it is found).
file(GLOB AEROBLOCKS_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(aeroblocks_analysis STATIC ${AEROBLOCKS_ANALYSIS_SOURCES})
target_include_directories(aeroblocks_analysis PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(aeroblocks_analysis PUBLIC aeroblocks_runtime Threads::Threads)
if(pagmo_FOUND)
  target_link_libraries(aeroblocks_analysis PUBLIC Pagmo::pagmo)
  target_compile_definitions(aeroblocks_analysis PUBLIC AEROBLOCKS_HAVE_PAGMO=1)
endif()
