# Plots rendered offscreen to PNG/SVG with Qt 6, optional: without Qt the library still
# builds and its entry point reports that plotting is unavailable.
file(GLOB AEROBLOCKS_PLOT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(AEROBLOCKS_PLOT_SOURCES)
  add_library(aeroblocks_plot STATIC ${AEROBLOCKS_PLOT_SOURCES})
  target_include_directories(aeroblocks_plot PUBLIC ${CMAKE_SOURCE_DIR})
  # InputError / RunError and did_you_mean come from the runtime core.
  target_link_libraries(aeroblocks_plot PUBLIC aeroblocks_runtime)
  # Consumers (the run command) know that plot_result() exists.
  target_compile_definitions(aeroblocks_plot PUBLIC AEROBLOCKS_HAVE_PLOT=1)
  if(Qt6_FOUND)
    target_link_libraries(aeroblocks_plot PRIVATE Qt6::Gui Qt6::Svg)
    target_compile_definitions(aeroblocks_plot PUBLIC AEROBLOCKS_HAVE_QT=1)
  endif()
endif()
