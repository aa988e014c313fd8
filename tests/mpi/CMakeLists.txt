# A study shared among processes by mpirun (analysis/process_group.h) gives the results of one
# process, and the refusals when MPI cannot be used. The two-process run uses loopback only.
find_program(AEROBLOCKS_MPIRUN NAMES mpirun mpiexec)
if(TARGET aeroblocks_mpi AND AEROBLOCKS_MPIRUN)
  add_test(NAME mpi_sweep_two_processes_match_one
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_two_processes.sh ${AEROBLOCKS_MPIRUN} $<TARGET_FILE:aeroblocks>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch)
  set_tests_properties(mpi_sweep_two_processes_match_one PROPERTIES LABELS default TIMEOUT 300)
  add_test(NAME mpi_simulated_flutter_two_processes_match_one
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/flutter_two_processes.sh ${AEROBLOCKS_MPIRUN} $<TARGET_FILE:aeroblocks>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch_flutter)
  set_tests_properties(mpi_simulated_flutter_two_processes_match_one PROPERTIES LABELS default TIMEOUT 300)
  if(TARGET aeroblocks_pagmo_ga)
    add_test(NAME mpi_pareto_design_two_processes_match_one
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/design_two_processes.sh ${AEROBLOCKS_MPIRUN} $<TARGET_FILE:aeroblocks>
                     ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch_design)
    set_tests_properties(mpi_pareto_design_two_processes_match_one PROPERTIES LABELS default TIMEOUT 300)
  endif()
endif()
add_test(NAME mpi_refused_without_module_or_for_one_computation
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/refusals.sh $<TARGET_FILE:aeroblocks> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/scratch_refusals)
set_tests_properties(mpi_refused_without_module_or_for_one_computation PROPERTIES LABELS default TIMEOUT 120)
