# CFD solver tests: coarse cases in the default label, grid and time-step studies in `slow`.
aeroblocks_add_test(cfd_tests grid_test.cc wall_grid_test.cc steady_test.cc unsteady_test.cc flap_deformation_test.cc LIBS aeroblocks_cfd)
aeroblocks_add_test(cfd_block_tests cfd_block_test.cc LIBS aeroblocks_cfd)
aeroblocks_add_test(cfd_cli_tests cfd_cli_test.cc LIBS aeroblocks_editing)
aeroblocks_add_test(cfd_validation_slow_tests validation_slow_test.cc LIBS aeroblocks_cfd LABELS slow)
# Isogai case A (diagrams/isogai_case_a.json): the section, its grid and steady flow, the
# diagram's conversion and a short coarse run; the flutter speed by simulation is `slow`.
aeroblocks_add_test(cfd_isogai_tests isogai_test.cc LIBS aeroblocks_cfd)
if(TARGET aeroblocks_analysis)
  aeroblocks_add_test(cfd_isogai_slow_tests isogai_slow_test.cc LIBS aeroblocks_analysis LABELS slow)
endif()
# RANS / laminar (docs/rans.md): the viscous terms and the SA model against independent values,
# coarse solver checks in the default label, the TMR and GAMM grid studies in `slow`.
aeroblocks_add_test(cfd_rans_tests viscous_test.cc rans_test.cc LIBS aeroblocks_cfd)
aeroblocks_add_test(cfd_rans_slow_tests rans_slow_test.cc LIBS aeroblocks_cfd LABELS slow)
# Transonic and pitching RANS (docs/rans_transonic.md): NACA 0012 at M 0.8 against Euler on a
# coarse grid in the default label; the grid studies, RAE 2822 and CT5 in `slow`.
aeroblocks_add_test(cfd_rans_transonic_tests rans_transonic_test.cc LIBS aeroblocks_cfd)
aeroblocks_add_test(cfd_rans_transonic_slow_tests rans_transonic_slow_test.cc LIBS aeroblocks_cfd LABELS slow)
# TMR's zero-pressure-gradient flat plate with SA as the O-grid's chord slit
# (docs/rans_flat_plate.md): the wall-profile extraction and a coarse case in the default label,
# the three-grid study in `slow`.
aeroblocks_add_test(cfd_rans_flat_plate_tests rans_flat_plate_test.cc LIBS aeroblocks_cfd)
aeroblocks_add_test(cfd_rans_flat_plate_slow_tests rans_flat_plate_slow_test.cc LIBS aeroblocks_cfd LABELS slow)
