find_package(GTest REQUIRED)
include(GoogleTest)

# python with the Debian packages (h5py, matplotlib): /usr/bin first, whatever PATH says
find_program(RUNOUT_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT RUNOUT_PYTHON)
  find_program(RUNOUT_PYTHON python3 REQUIRED)
endif()

# each module's tests in the folder of its name (tests/core for src/core, ...); the solver
# modules' tests in one executable, labelled `unit`
add_executable(unit_tests
  lbm/test_lattice.cpp core/test_config.cpp core/test_units.cpp lbm/test_fluid.cpp lbm/test_discs.cpp
  coupling/test_coupling.cpp dem/test_dem.cpp dem/test_pour.cpp analysis/test_analysis.cpp setup/test_setup.cpp
  analysis/test_metrics.cpp analysis/test_heap.cpp lbm/test_behind.cpp analysis/test_fields.cpp)
target_link_libraries(unit_tests PRIVATE runout_core runout_lbm runout_dem runout_coupling runout_setup runout_analysis
                      runout_snapshot GTest::gtest_main)
runout_include_view(unit_tests test_unit core lbm dem coupling setup analysis snapshot)
# ctest runs tests side by side (-j2 on 2 cores): OpenMP threads must not spin on a
# barrier while another test holds the core
set(RUNOUT_TEST_ENV "OMP_WAIT_POLICY=PASSIVE")
gtest_discover_tests(unit_tests PROPERTIES LABELS unit ENVIRONMENT "${RUNOUT_TEST_ENV}" DISCOVERY_TIMEOUT 60)

# the OpenCL backend against the CPU solver (PoCL's CPU device; skipped where there is none)
add_executable(opencl_tests opencl/test_opencl_fluid.cpp opencl/test_opencl_discs.cpp opencl/test_opencl_grains.cpp
                            opencl/test_opencl_coupled.cpp)
target_link_libraries(opencl_tests PRIVATE runout_opencl runout_coupling runout_lbm runout_dem GTest::gtest_main)
runout_include_view(opencl_tests test_opencl core lbm dem coupling opencl)
gtest_discover_tests(opencl_tests PROPERTIES LABELS unit ENVIRONMENT "${RUNOUT_TEST_ENV}" TIMEOUT 120 DISCOVERY_TIMEOUT 60)
# the device check scripts/gpu-check runs on a GPU machine (links only the solver and OpenCL
# modules, so it travels with libstdc++ and libgomp alone); here on PoCL, small
add_executable(gpu_check opencl/gpu_check.cpp)
target_link_libraries(gpu_check PRIVATE runout_scenario nlohmann_json::nlohmann_json)
runout_include_view(gpu_check gpu_check core lbm dem coupling setup analysis snapshot opencl scenario)
add_test(NAME opencl_gpu_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/gpu-check --build ${CMAKE_BINARY_DIR}
                                       --out ${CMAKE_CURRENT_BINARY_DIR}/gpu_check_out --quick)
set_tests_properties(opencl_gpu_check PROPERTIES LABELS unit TIMEOUT 300)
# within --budget: the parts that may not fit are skipped, each part a JSON line as it ends
add_test(NAME opencl_gpu_check_budget
         COMMAND sh -c "rm -rf \"$1\"; \"$0\"/scripts/gpu-check --build \"$2\" --out \"$1\" --quick --budget 25 > /dev/null && \"$3\" -c 'import json,sys; L=[json.loads(l) for l in open(sys.argv[1])]; parts=[l[\"part\"] for l in L]; assert parts[0] == \"devices\" and parts[-1] == \"all\", parts; assert \"equivalence\" in parts and any(\"skipped\" in l for l in L), L; print(\"budget ok:\", parts)' \"$1\"/gpu-check.json"
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/gpu_check_budget ${CMAKE_BINARY_DIR} ${RUNOUT_PYTHON})
set_tests_properties(opencl_gpu_check_budget PROPERTIES LABELS unit TIMEOUT 300)
# the bundle as a bare machine runs it (env -i, its own loader and glibc)
add_test(NAME opencl_gpu_bundle
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/opencl/check_bundle.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/gpu_bundle ${RUNOUT_PYTHON})
set_tests_properties(opencl_gpu_bundle PROPERTIES LABELS unit TIMEOUT 300 RUN_SERIAL TRUE)

# HDF5 files, checkpoints and resume (src/io with the scenarios)
add_executable(io_tests io/test_h5.cpp io/test_resume.cpp io/test_fuzz.cpp io/test_run_summary.cpp)
target_link_libraries(io_tests PRIVATE runout_io runout_scenario GTest::gtest_main)
target_compile_definitions(io_tests PRIVATE RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
runout_include_view(io_tests test_io core io snapshot scenario lbm dem coupling setup analysis)
gtest_discover_tests(io_tests PROPERTIES LABELS unit ENVIRONMENT "${RUNOUT_TEST_ENV}" TIMEOUT 300 DISCOVERY_TIMEOUT 60)

# a collapse compiled from its config, and the configs the commands derive from one
add_executable(scenario_tests scenario/test_spec.cpp)
target_link_libraries(scenario_tests PRIVATE runout_scenario GTest::gtest_main)
runout_include_view(scenario_tests test_scenario core lbm dem coupling setup analysis snapshot opencl scenario)
gtest_discover_tests(scenario_tests PROPERTIES LABELS unit ENVIRONMENT "${RUNOUT_TEST_ENV}" TIMEOUT 120 DISCOVERY_TIMEOUT 60)

# snapshot and exchange channels (threaded; also the target the tsan preset checks)
add_executable(snapshot_tests snapshot/test_channels.cpp)
target_link_libraries(snapshot_tests PRIVATE runout_snapshot GTest::gtest_main)
runout_include_view(snapshot_tests test_snapshot snapshot)
gtest_discover_tests(snapshot_tests PROPERTIES LABELS unit TIMEOUT 120 DISCOVERY_TIMEOUT 60)

# the window's solver lanes (pause, step, cancel, lockstep) without a window; threaded, so
# also worth a tsan build
add_executable(gui_lane_tests app/test_gui_lane.cpp)
target_link_libraries(gui_lane_tests PRIVATE runout_app GTest::gtest_main)
runout_include_view(gui_lane_tests test_gui_lane app)
gtest_discover_tests(gui_lane_tests PROPERTIES LABELS unit TIMEOUT 300 DISCOVERY_TIMEOUT 60
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")

# renderer and frame files, offscreen (OSMesa; no display), labelled `render`
add_executable(render_tests render/test_render.cpp render/test_frames.cpp)
target_link_libraries(render_tests PRIVATE runout_render GTest::gtest_main)
runout_include_view(render_tests test_render render)
target_compile_definitions(render_tests PRIVATE RUNOUT_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
# ENVIRONMENT_MODIFICATION: prove the headless path needs no display at all
gtest_discover_tests(render_tests PROPERTIES LABELS render TIMEOUT 120 DISCOVERY_TIMEOUT 60
                     ENVIRONMENT_MODIFICATION "DISPLAY=unset:;WAYLAND_DISPLAY=unset:")

# the same renderer in a GLFW window, under a virtual X server
find_program(XVFB_RUN xvfb-run REQUIRED)
add_executable(render_window_tests render/test_window.cpp)
target_link_libraries(render_window_tests PRIVATE runout_render_glfw GTest::gtest_main)
runout_include_view(render_window_tests test_render_window render)
target_compile_definitions(render_window_tests PRIVATE RUNOUT_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
add_test(NAME render_window COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x720x24" $<TARGET_FILE:render_window_tests>)
# under ASan: the GLX driver Mesa loads for the window is gone at exit, so its leaks have no
# module a suppression could name; leak checking is off for this one test
set_tests_properties(render_window PROPERTIES LABELS render TIMEOUT 120 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")

# `runout gui` in a virtual X server: 60 frames and a screenshot of the whole window
add_executable(check_png render/check_png.cpp)
target_link_libraries(check_png PRIVATE PkgConfig::STB)
add_test(NAME gui_window COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_gui.sh $<TARGET_FILE:runout> ${XVFB_RUN}
         $<TARGET_FILE:check_png> ${PROJECT_SOURCE_DIR}/configs/teaching/hydroplaning.toml
         ${CMAKE_CURRENT_BINARY_DIR}/gui_window.png)
set_tests_properties(gui_window PROPERTIES LABELS render TIMEOUT 300
                     ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0;OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
# two live lanes in lockstep show the same t/tau_c (configs/tiny.toml runs ~2 tau_c in 300 frames)
add_test(NAME gui_lanes_in_step COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_gui.sh $<TARGET_FILE:runout> ${XVFB_RUN}
         $<TARGET_FILE:check_png> ${PROJECT_SOURCE_DIR}/configs/tiny.toml
         ${CMAKE_CURRENT_BINARY_DIR}/gui_lanes_in_step.png 300 0.3)
set_tests_properties(gui_lanes_in_step PROPERTIES LABELS render TIMEOUT 300
                     ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0;OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
# the sidebar's buttons through the RUNOUT_GUI_SCRIPT hook (pause, step, restart, capture)
add_test(NAME gui_controls COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_gui_controls.sh $<TARGET_FILE:runout> ${XVFB_RUN}
         $<TARGET_FILE:check_png> ${PROJECT_SOURCE_DIR}/configs/teaching/hydroplaning.toml
         ${CMAKE_CURRENT_BINARY_DIR}/gui_controls)
set_tests_properties(gui_controls PROPERTIES LABELS render TIMEOUT 300
                     ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0;OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
# run.xdmf opened in ParaView where it is installed (label paraview; skipped elsewhere)
add_test(NAME paraview_xdmf COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_paraview.sh $<TARGET_FILE:runout>
         ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/paraview_xdmf)
set_tests_properties(paraview_xdmf PROPERTIES LABELS paraview TIMEOUT 300 SKIP_RETURN_CODE 77)

# replays of saved runs: --seek, two runs side by side, bad run directories
add_test(NAME gui_replay COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_gui_replay.sh $<TARGET_FILE:runout> ${XVFB_RUN}
         $<TARGET_FILE:check_png> ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/gui_replay
         ${RUNOUT_PYTHON})
set_tests_properties(gui_replay PROPERTIES LABELS render TIMEOUT 300
                     ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0;OMP_WAIT_POLICY=PASSIVE")
# the pore pressure's coarse-graining, mask and the grains' opacity reach run.h5 and the frames
add_test(NAME pore_pressure_keys COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_pore_pressure_keys.sh $<TARGET_FILE:runout>
         ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/pore_pressure_keys ${RUNOUT_PYTHON})
set_tests_properties(pore_pressure_keys PROPERTIES LABELS render TIMEOUT 300
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
# bad input: exit 2 with a message; no display: a clear exit 4
add_test(NAME gui_errors COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_gui_errors.sh $<TARGET_FILE:runout>
         ${PROJECT_SOURCE_DIR}/configs/teaching/hydroplaning.toml ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(gui_errors PROPERTIES LABELS render TIMEOUT 120)

# the headless binaries must not link libGL (it would shadow OSMesa's GL symbols)
foreach(t runout render_tests)
  add_test(NAME no_libgl_${t}
           COMMAND sh -c "readelf -d \"$1\" | grep NEEDED > /dev/null && ! readelf -d \"$1\" | grep -E 'NEEDED.*(libGL\\.so|libGLX|libOpenGL|libEGL)'" _ $<TARGET_FILE:${t}>)
  set_tests_properties(no_libgl_${t} PROPERTIES LABELS render)
endforeach()
# runout links GLFW for `gui` (libglfw needs only libX11); a headless render must still never
# load libGL, not even through a dependency: the dynamic loader's log of an offscreen frame
add_test(NAME no_libgl_loaded_run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/smoke/no_libgl_loaded.sh $<TARGET_FILE:runout>
                 ${CMAKE_CURRENT_BINARY_DIR}/no_libgl_loaded.log)
set_tests_properties(no_libgl_loaded_run PROPERTIES LABELS render ENVIRONMENT_MODIFICATION "DISPLAY=unset:;WAYLAND_DISPLAY=unset:")

# validation cases through the command line, labelled `validation`; one thread each, since
# ctest already runs two at a time
function(runout_validation name)
  set(threads --threads 1)
  if("--threads" IN_LIST ARGN)
    set(threads "")
  endif()
  add_test(NAME validate_${name}
           COMMAND runout validate ${ARGN} ${threads} --out ${CMAKE_CURRENT_BINARY_DIR}/validation_${name})
  set_tests_properties(validate_${name} PROPERTIES LABELS validation ENVIRONMENT "${RUNOUT_TEST_ENV}")
endfunction()
runout_validation(cavity cavity)
runout_validation(cavity_mrt cavity --set fluid.collision=mrt)
runout_validation(poiseuille poiseuille)
# MRT is not exact for the forced Poiseuille flow (about 1e-6 of u_max here): its own bound
runout_validation(poiseuille_mrt poiseuille --set fluid.collision=mrt --set poiseuille.tolerance=1e-5)
runout_validation(taylor_green taylor-green)
runout_validation(taylor_green_float taylor-green --set fluid.precision=float)
# the same cases with the fluid on the OpenCL device (PoCL here): the same numbers as the CPU
runout_validation(poiseuille_opencl poiseuille --set fluid.backend=opencl)
runout_validation(cavity_opencl cavity --set fluid.backend=opencl --threads 2)
runout_validation(taylor_green_opencl taylor-green --set fluid.backend=opencl)
runout_validation(taylor_green_opencl_float taylor-green --set fluid.backend=opencl --set fluid.precision=float)
# Schaefer-Turek 2D-1 at D = 20 nodes (CI size): C_D within 3 %, dp within 5 %; --full checks 1 % and 2 % at D = 40
runout_validation(cylinder cylinder)
# float storage: its links also do their arithmetic in float (C_D and dp within 2e-5 of the double run)
runout_validation(cylinder_float cylinder --set fluid.precision=float)

# the square array of cylinders against Sangani & Acrivos (3 %), and a deposit's Darcy
# permeability at dx 0.14 and 0.2 mm (--full: 0.1, 0.14, 0.2 mm and 0.8, 0.85 R)
runout_validation(permeability permeability)

# the module walls of DESIGN.md, checked on the sources
add_test(NAME module_walls COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-walls ${CMAKE_SOURCE_DIR}/src)
set_tests_properties(module_walls PROPERTIES LABELS unit)

# DEM validation cases (REFERENCES.md, linear spring-dashpot); small scenes, one thread unless
# the case is about threads
runout_validation(dem_collision dem-collision --threads 1)
runout_validation(dem_collision_e09 dem-collision --set grains.restitution=0.9 --threads 1)
runout_validation(dem_energy dem-energy --threads 1)
runout_validation(dem_incline dem-incline --threads 1)
# the same cases with the grains on the OpenCL device (PoCL here): within the same tolerances
runout_validation(dem_collision_opencl dem-collision --set grains.backend=opencl)
runout_validation(dem_energy_opencl dem-energy --set grains.backend=opencl)
runout_validation(dem_incline_opencl dem-incline --set grains.backend=opencl)
# ~2300 grains: the packing of a 350-grain column moves by +-0.02 from one seed to the next
runout_validation(deposition deposition --set column.length=0.15 --set column.height=0.03 --set setup.cache=false --threads 1)
# a heap of 700 grains poured from a point at 50 a second: its angle against sand's 30-35 deg
# (five seeds at this size: 32.4-34.4 deg; docs/departures.md)
runout_validation(repose repose --threads 1)
runout_validation(dem_determinism_1 dem-determinism --threads 1)
runout_validation(dem_determinism_2 dem-determinism --threads 2)
# the two-thread case waits at barriers: sleep there rather than spin, so a busy machine
# (ctest -j, other jobs) does not starve it
set_tests_properties(validate_dem_determinism_2 PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")

# the dry collapse end to end through `runout run`, and its config errors
add_test(NAME collapse_small COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_collapse.sh $<TARGET_FILE:runout>
         ${CMAKE_SOURCE_DIR}/configs/validation/collapse_small.toml ${CMAKE_CURRENT_BINARY_DIR}/collapse_small
         ${RUNOUT_PYTHON})
set_tests_properties(collapse_small PROPERTIES LABELS validation)
add_test(NAME collapse_config_errors COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_collapse_errors.sh $<TARGET_FILE:runout>
         ${CMAKE_SOURCE_DIR}/configs/validation/collapse_small.toml ${CMAKE_CURRENT_BINARY_DIR}/collapse_errors)
set_tests_properties(collapse_config_errors PROPERTIES LABELS unit)

# OpenCL opened at run time: PoCL's device listed, no loader and no platform are states
add_test(NAME opencl_devices
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/opencl/check_devices.sh $<TARGET_FILE:runout> ${RUNOUT_PYTHON}
                 ${CMAKE_CURRENT_BINARY_DIR}/opencl_devices)
set_tests_properties(opencl_devices PROPERTIES LABELS unit TIMEOUT 120)
# configs/tiny.toml on the OpenCL device and on the CPU, and a run switched between them
add_test(NAME opencl_collapse_tiny
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/opencl/check_tiny.sh $<TARGET_FILE:runout>
                 ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/opencl_collapse_tiny ${RUNOUT_PYTHON})
set_tests_properties(opencl_collapse_tiny PROPERTIES LABELS validation TIMEOUT 300)
add_test(NAME opencl_grains_tiny
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/opencl/check_grains.sh $<TARGET_FILE:runout>
                 ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/opencl_grains_tiny ${RUNOUT_PYTHON})
set_tests_properties(opencl_grains_tiny PROPERTIES LABELS validation TIMEOUT 300)

# every run's breakdown of its wall time (summary.json timing, the printed table) and the
# plan's range beside it
add_test(NAME run_timing
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_timing.sh $<TARGET_FILE:runout>
                 ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/run_timing ${RUNOUT_PYTHON})
set_tests_properties(run_timing PROPERTIES LABELS cli TIMEOUT 300)

# number flags: NaN, infinities and out-of-range values refused in plain words
add_test(NAME numeric_flags COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_numeric_flags.sh $<TARGET_FILE:runout>)
set_tests_properties(numeric_flags PROPERTIES LABELS cli)

# several unknown keys reported at once, --set keys' did-you-mean, exit 4 for a missing input
add_test(NAME damaged_runs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_damaged.sh $<TARGET_FILE:runout>
                 ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/damaged_runs)
set_tests_properties(damaged_runs PROPERTIES LABELS cli
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
add_test(NAME config_errors
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_config_errors.sh $<TARGET_FILE:runout>
                 ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/config_errors)
set_tests_properties(config_errors PROPERTIES LABELS cli)

# a run directory has one owner at a time
add_test(NAME run_lock
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_run_lock.sh $<TARGET_FILE:runout>
                 ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/run_lock)
set_tests_properties(run_lock PROPERTIES LABELS cli TIMEOUT 300)

# checkpoints, kill -9, SIGTERM and --resume on a shortened configs/tiny.toml (label `smoke`)
add_test(NAME smoke_resume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/smoke/resume.sh $<TARGET_FILE:runout>
                 ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/smoke_resume ${RUNOUT_PYTHON})
set_tests_properties(smoke_resume PROPERTIES LABELS smoke TIMEOUT 900)

# a run that stops at an instability: series kept, diagnostic.h5, --resume refused,
# --resume --from-diagnostic (label `smoke`)
add_test(NAME smoke_unstable
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/smoke/unstable.sh $<TARGET_FILE:runout>
                 ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/smoke_unstable ${RUNOUT_PYTHON})
set_tests_properties(smoke_unstable PROPERTIES LABELS smoke TIMEOUT 600)

# configs/tiny.toml end to end, then `runout analyze` on it (text and JSON) and on broken
# run directories (exit 4)
add_test(NAME analyze_tiny COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_analyze.sh $<TARGET_FILE:runout>
         ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/analyze_tiny ${RUNOUT_PYTHON})
set_tests_properties(analyze_tiny PROPERTIES LABELS validation TIMEOUT 600 ENVIRONMENT "${RUNOUT_TEST_ENV}")

# configs/tiny.toml end to end with frames and video (label `smoke`)
add_test(NAME smoke_tiny_frames
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/smoke/tiny_frames.sh $<TARGET_FILE:runout>
                 ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/smoke_tiny ${RUNOUT_PYTHON})
set_tests_properties(smoke_tiny_frames PROPERTIES LABELS smoke TIMEOUT 600
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")

# every shipped config loads, passes its checks and has a plan (label `unit`)
file(GLOB RUNOUT_SHIPPED_CONFIGS ${PROJECT_SOURCE_DIR}/configs/*.toml ${PROJECT_SOURCE_DIR}/configs/paper/*.toml
     ${PROJECT_SOURCE_DIR}/configs/validation/*.toml ${PROJECT_SOURCE_DIR}/configs/teaching/*.toml)
# sweep files (sweep.toml) are checked by shipped_sweeps_check below
list(FILTER RUNOUT_SHIPPED_CONFIGS EXCLUDE REGEX "/sweep\\.toml$")
add_test(NAME shipped_configs_check
         COMMAND sh -c "for f in \"$@\"; do \"$0\" run \"$f\" --check > /dev/null || { echo \"$f failed\"; exit 1; }; done; echo \"$# configs ok\""
                 $<TARGET_FILE:runout> ${RUNOUT_SHIPPED_CONFIGS})
set_tests_properties(shipped_configs_check PROPERTIES LABELS unit)
# run --check --json: one JSON object with the plan's keys, for a submerged and a dry case
add_test(NAME check_json
         COMMAND sh -c "\"$0\" run \"$1\" --check --json > \"$3\"/check_wet.json && \"$0\" run \"$2\" --check --json > \"$3\"/check_dry.json && \"$4\" -c 'import json,sys; w=json.load(open(sys.argv[1])); d=json.load(open(sys.argv[2])); keys=[\"grains\",\"nx\",\"ny\",\"domain_length_m\",\"domain_height_m\",\"fluid_steps\",\"memory_bytes\",\"expected_wall_s\",\"precision\"]; assert all(k in w and k in d for k in keys), (w, d); assert w[\"nx\"] == 5590 and w[\"fluid_steps\"] > 0 and w[\"memory_bytes\"] > 0, w; assert d[\"nx\"] == 0 and d[\"domain_length_m\"] == w[\"domain_length_m\"], d; print(\"plans ok\")' \"$3\"/check_wet.json \"$3\"/check_dry.json"
                 $<TARGET_FILE:runout> ${PROJECT_SOURCE_DIR}/configs/paper/submerged_v10k_s7p5.toml
                 ${PROJECT_SOURCE_DIR}/configs/paper/dry_v10k_s7p5.toml ${CMAKE_CURRENT_BINARY_DIR} ${RUNOUT_PYTHON})
set_tests_properties(check_json PROPERTIES LABELS unit)
# every shipped sweep: each case loads and passes the run --check checks
add_test(NAME shipped_sweeps_check
         COMMAND sh -c "for f in \"$@\"; do \"$0\" sweep \"$f\" --check > /dev/null || { echo \"$f failed\"; exit 1; }; done; echo \"$# sweeps ok\""
                 $<TARGET_FILE:runout> ${PROJECT_SOURCE_DIR}/configs/paper/sweep.toml ${PROJECT_SOURCE_DIR}/configs/teaching/sweep.toml)
set_tests_properties(shipped_sweeps_check PROPERTIES LABELS unit)

# --video without ffmpeg on PATH: exit 4 at start, nothing written
add_test(NAME video_needs_ffmpeg
         COMMAND sh -c "rm -rf \"$2\"; PATH=/nonexistent \"$0\" run \"$1\" --video --out \"$2\"; rc=$?; [ $rc -eq 4 ] && [ ! -e \"$2\" ] || { echo \"exit $rc, out exists: $(ls -d \"$2\" 2>/dev/null)\"; exit 1; }"
                 $<TARGET_FILE:runout> ${PROJECT_SOURCE_DIR}/configs/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/no_ffmpeg)
set_tests_properties(video_needs_ffmpeg PROPERTIES LABELS unit)

# sweeps: helpers (names, threshold volume), bad sweep files and path-escaping values,
# tables and figures from constructed case folders (label `unit`), and the 4-case tiny sweep under mpirun with its SLURM script and figures
# (label `smoke`)
add_executable(sweep_tests sweep/test_sweep.cpp)
target_link_libraries(sweep_tests PRIVATE runout_sweep GTest::gtest_main)
target_compile_definitions(sweep_tests PRIVATE RUNOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
runout_include_view(sweep_tests test_sweep sweep)
gtest_discover_tests(sweep_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
add_test(NAME sweep_errors
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep/check_errors.sh $<TARGET_FILE:runout> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/sweep_errors)
set_tests_properties(sweep_errors PROPERTIES LABELS unit TIMEOUT 300
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
add_test(NAME sweep_collect_threshold
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep/check_collect.sh $<TARGET_FILE:runout> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/sweep_collect)
set_tests_properties(sweep_collect_threshold PROPERTIES LABELS unit TIMEOUT 300)
add_test(NAME sweep_results_budget
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep/check_results.sh $<TARGET_FILE:runout> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/sweep_results)
set_tests_properties(sweep_results_budget PROPERTIES LABELS smoke TIMEOUT 600
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
add_test(NAME sweep_stretches
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep/check_stretches.sh $<TARGET_FILE:runout> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/sweep_stretches)
set_tests_properties(sweep_stretches PROPERTIES LABELS smoke TIMEOUT 600
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
# configs/paper/ is generated: the files are what tools/make_paper_configs.py writes
add_test(NAME paper_configs_generated COMMAND ${RUNOUT_PYTHON} ${PROJECT_SOURCE_DIR}/tools/make_paper_configs.py --check)
set_tests_properties(paper_configs_generated PROPERTIES LABELS unit)
add_test(NAME sweep_further_deposits
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep/check_further.sh $<TARGET_FILE:runout> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/sweep_further)
set_tests_properties(sweep_further_deposits PROPERTIES LABELS smoke TIMEOUT 600
                     ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
add_test(NAME sweep_findings_over_deposits
         COMMAND ${RUNOUT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sweep/test_findings.py ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_findings_over_deposits PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME sweep_adopt_case
         COMMAND ${RUNOUT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sweep/test_adopt.py ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:runout> ${CMAKE_CURRENT_BINARY_DIR}/sweep_adopt)
set_tests_properties(sweep_adopt_case PROPERTIES LABELS unit TIMEOUT 120)
find_program(MPIRUN mpirun)
if(MPIRUN)
  add_test(NAME sweep_tiny_mpi
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep/check_sweep.sh $<TARGET_FILE:runout> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/sweep_tiny)
  set_tests_properties(sweep_tiny_mpi PROPERTIES LABELS smoke TIMEOUT 600
                       ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;RUNOUT_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
else()
  message(WARNING "mpirun not found (scripts/deps installs openmpi-bin): test sweep_tiny_mpi left out")
endif()
