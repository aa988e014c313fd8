# HDF5 results (results/hdf5_results.h) through the built `aeroblocks run --out *.h5`.
if(NOT TARGET aeroblocks_hdf5)
  return()
endif()
aeroblocks_add_test(results_tests hdf5_results_test.cc LIBS aeroblocks_hdf5)
add_dependencies(results_tests aeroblocks)
