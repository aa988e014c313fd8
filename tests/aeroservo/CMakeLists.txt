# Unit tests of the aeroservoelastic blocks (against independent answers), the linear flutter
# check, and the BACT diagram tests.
file(GLOB aeroservo_unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(FILTER aeroservo_unit_tests EXCLUDE REGEX "bact_diagram_test\\.cc$")
aeroblocks_add_test(aeroservo_tests ${aeroservo_unit_tests} ${CMAKE_CURRENT_SOURCE_DIR}/bact_model.cc)
target_compile_definitions(aeroservo_tests PRIVATE AEROBLOCKS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bact_diagram_test.cc)
  aeroblocks_add_test(aeroservo_diagram_tests ${CMAKE_CURRENT_SOURCE_DIR}/bact_diagram_test.cc
                      ${CMAKE_CURRENT_SOURCE_DIR}/bact_model.cc)
  target_compile_definitions(aeroservo_diagram_tests PRIVATE AEROBLOCKS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
