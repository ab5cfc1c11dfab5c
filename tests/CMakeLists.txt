find_package(GTest REQUIRED)
include(GoogleTest)

# unit tests: one executable, labelled `unit`
add_executable(unit_tests
  unit/test_lattice.cpp unit/test_config.cpp unit/test_units.cpp unit/test_fluid.cpp unit/test_discs.cpp unit/test_coupling.cpp)
target_link_libraries(unit_tests PRIVATE runout_core runout_lbm runout_dem runout_coupling GTest::gtest_main)
runout_include_view(unit_tests test_unit core lbm dem coupling)
# ctest runs tests side by side (-j2 on 2 cores): OpenMP threads must not spin on a
# barrier while another test holds the core
set(RUNOUT_TEST_ENV "OMP_WAIT_POLICY=PASSIVE")
gtest_discover_tests(unit_tests PROPERTIES LABELS unit ENVIRONMENT "${RUNOUT_TEST_ENV}" DISCOVERY_TIMEOUT 60)

# validation cases through the command line, labelled `validation`; one thread each, since
# ctest already runs two at a time
function(runout_validation name)
  add_test(NAME validate_${name}
           COMMAND runout validate ${ARGN} --threads 1 --out ${CMAKE_CURRENT_BINARY_DIR}/validation_${name})
  set_tests_properties(validate_${name} PROPERTIES LABELS validation ENVIRONMENT "${RUNOUT_TEST_ENV}")
endfunction()
runout_validation(cavity cavity)
runout_validation(cavity_mrt cavity --set fluid.collision=mrt)
runout_validation(poiseuille poiseuille)
# MRT is not exact for the forced Poiseuille flow (about 1e-6 of u_max here): its own bound
runout_validation(poiseuille_mrt poiseuille --set fluid.collision=mrt --set poiseuille.tolerance=1e-5)
runout_validation(taylor_green taylor-green)
runout_validation(taylor_green_float taylor-green --set fluid.precision=float)
# Schaefer-Turek 2D-1 at D = 20 nodes (CI size): C_D within 3 %, dp within 5 %; --full checks 1 % and 2 % at D = 40
runout_validation(cylinder cylinder)

# the module walls of DESIGN.md, checked on the sources
add_test(NAME module_walls COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-walls ${CMAKE_SOURCE_DIR}/src)
set_tests_properties(module_walls PROPERTIES LABELS unit)
