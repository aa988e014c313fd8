# CFD solver tests: coarse cases in the default label, grid and time-step studies in `slow`.
aeroblocks_add_test(cfd_tests grid_test.cc steady_test.cc unsteady_test.cc LIBS aeroblocks_cfd)
