find_package(GTest REQUIRED)
include(GoogleTest)

# unit tests: one executable, labelled `unit`
add_executable(unit_tests
  unit/test_lattice.cpp unit/test_config.cpp unit/test_units.cpp unit/test_fluid.cpp
  unit/test_dem.cpp unit/test_analysis.cpp unit/test_setup.cpp)
target_link_libraries(unit_tests PRIVATE runout_core runout_lbm runout_dem runout_setup runout_analysis GTest::gtest_main)
runout_include_view(unit_tests test_unit core lbm dem setup analysis)
# OMP_WAIT_POLICY=passive: threaded tests sleep at barriers instead of spinning, so a busy
# machine (ctest -j, other jobs) does not starve them; results do not depend on it
gtest_discover_tests(unit_tests PROPERTIES LABELS unit ENVIRONMENT "OMP_WAIT_POLICY=passive" DISCOVERY_TIMEOUT 60)

# validation cases through the command line, labelled `validation`
function(runout_validation name)
  add_test(NAME validate_${name} COMMAND runout validate ${ARGN} --out ${CMAKE_CURRENT_BINARY_DIR}/validation_${name})
  set_tests_properties(validate_${name} PROPERTIES LABELS validation)
endfunction()
runout_validation(cavity cavity)
runout_validation(cavity_mrt cavity --set fluid.collision=mrt)
runout_validation(poiseuille poiseuille)
# MRT is not exact for the forced Poiseuille flow (about 1e-6 of u_max here): its own bound
runout_validation(poiseuille_mrt poiseuille --set fluid.collision=mrt --set poiseuille.tolerance=1e-5)
runout_validation(taylor_green taylor-green)
runout_validation(taylor_green_float taylor-green --set fluid.precision=float)

# the module walls of DESIGN.md, checked on the sources
add_test(NAME module_walls COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-walls ${CMAKE_SOURCE_DIR}/src)
set_tests_properties(module_walls PROPERTIES LABELS unit)

# DEM validation cases (REFERENCES.md, linear spring-dashpot); small scenes, one thread unless
# the case is about threads
runout_validation(dem_collision dem-collision --threads 1)
runout_validation(dem_collision_e09 dem-collision --set grains.restitution=0.9 --threads 1)
runout_validation(dem_energy dem-energy --threads 1)
runout_validation(dem_incline dem-incline --threads 1)
runout_validation(deposition deposition --set column.length=0.06 --set column.height=0.012 --set setup.cache=false --threads 1)
runout_validation(dem_determinism_1 dem-determinism --threads 1)
runout_validation(dem_determinism_2 dem-determinism --threads 2)
# the two-thread case waits at barriers: sleep there rather than spin, so a busy machine
# (ctest -j, other jobs) does not starve it
set_tests_properties(validate_dem_determinism_2 PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")

# the dry collapse end to end through `runout run`, and its config errors
add_test(NAME collapse_small COMMAND ${CMAKE_COMMAND} -DRUNOUT=$<TARGET_FILE:runout>
         -DCONFIG=${CMAKE_SOURCE_DIR}/configs/validation/collapse_small.toml
         -DOUT=${CMAKE_CURRENT_BINARY_DIR}/collapse_small -P ${CMAKE_CURRENT_SOURCE_DIR}/check_collapse.cmake)
set_tests_properties(collapse_small PROPERTIES LABELS validation)
add_test(NAME collapse_config_errors COMMAND ${CMAKE_COMMAND} -DRUNOUT=$<TARGET_FILE:runout>
         -DCONFIG=${CMAKE_SOURCE_DIR}/configs/validation/collapse_small.toml
         -DOUT=${CMAKE_CURRENT_BINARY_DIR}/collapse_errors -P ${CMAKE_CURRENT_SOURCE_DIR}/check_collapse_errors.cmake)
set_tests_properties(collapse_config_errors PROPERTIES LABELS unit)
