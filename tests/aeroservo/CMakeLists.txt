# Unit tests of the aeroservoelastic blocks (against independent answers), the linear flutter
# check, and the BACT diagram tests (through the simulator) with their allocation count.
file(GLOB aeroservo_unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(FILTER aeroservo_unit_tests EXCLUDE REGEX "bact_(diagram|allocation)_test\\.cc$")
# The independent BACT model (matrix exponentials: 40 s to compile) once for both programs.
add_library(aeroservo_bact_model STATIC ${CMAKE_CURRENT_SOURCE_DIR}/bact_model.cc)
target_link_libraries(aeroservo_bact_model PUBLIC aeroblocks_runtime Eigen3::Eigen)
aeroblocks_precompiled_headers(aeroservo_bact_model)
aeroblocks_add_test(aeroservo_tests ${aeroservo_unit_tests} LIBS aeroservo_bact_model)
aeroblocks_add_test(aeroservo_diagram_tests ${CMAKE_CURRENT_SOURCE_DIR}/bact_diagram_test.cc LIBS aeroservo_bact_model)
# Its own executable: the heap-call counter replaces the allocator for all of it (plain build).
aeroblocks_add_test(aeroservo_allocation_tests ${CMAKE_CURRENT_SOURCE_DIR}/bact_allocation_test.cc LIBS aeroblocks_allocation_counter)
