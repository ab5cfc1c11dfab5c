# the version and git commit, refreshed on every build (cmake/version.cmake)
set(RUNOUT_VERSION_CPP "${CMAKE_BINARY_DIR}/generated/version.cpp")
add_custom_target(runout_version
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DOUT=${RUNOUT_VERSION_CPP} -DVERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS "${RUNOUT_VERSION_CPP}"
  COMMENT "Version and git commit"
  VERBATIM)

# modules and their allowed edges (DESIGN.md section 2); lbm and dem never see each other
runout_module(core
  SOURCES core/config.cpp core/units.cpp core/log.cpp core/error.cpp "${RUNOUT_VERSION_CPP}"
  LIBS tomlplusplus::tomlplusplus Eigen3::Eigen)
add_dependencies(runout_core runout_version)
runout_module(lbm
  SOURCES lbm/fluid.cpp lbm/geometry.cpp lbm/solid_map.cpp
  DEPS core
  LIBS OpenMP::OpenMP_CXX)
runout_module(dem
  SOURCES dem/dem.cpp dem/neighbours.cpp dem/contacts.cpp dem/integrate.cpp dem/state_io.cpp
  DEPS core
  LIBS OpenMP::OpenMP_CXX)
# the pair kernel gathers 8 pairs per AVX-512 vector (GCC prefers 256-bit vectors otherwise);
# a preference only, harmless without AVX-512
if(RUNOUT_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(dem/contacts.cpp dem/integrate.cpp PROPERTIES COMPILE_OPTIONS -mprefer-vector-width=512)
endif()
runout_module(setup
  SOURCES setup/column.cpp
  DEPS core dem)
runout_module(snapshot
  SOURCES snapshot/snapshot.cpp
  DEPS core
  LIBS Threads::Threads)
# pure functions of grain arrays and snapshots: sees core and snapshot, never solver internals
runout_module(analysis
  SOURCES analysis/runout.cpp analysis/metrics.cpp analysis/fields.cpp
  DEPS core snapshot)
runout_module(coupling
  SOURCES coupling/coupled.cpp
  DEPS core lbm dem)
# OpenCL loaded at run time (the loader opened with dlopen, never linked): the only module
# that sees OpenCL; it implements lbm's fluid, dem's stepper and coupling's force link
set(RUNOUT_KERNELS kernels/d2q9_step.cl kernels/discs.cl kernels/dem.cl)
set(RUNOUT_KERNELS_CPP "${CMAKE_BINARY_DIR}/generated/opencl_kernels.cpp")
list(TRANSFORM RUNOUT_KERNELS PREPEND "${PROJECT_SOURCE_DIR}/" OUTPUT_VARIABLE RUNOUT_KERNELS_ABS)
add_custom_command(
  OUTPUT "${RUNOUT_KERNELS_CPP}"
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DOUT=${RUNOUT_KERNELS_CPP}
          "-DFILES=${RUNOUT_KERNELS}" -DMODULE=opencl -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${RUNOUT_KERNELS_ABS} ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding the OpenCL kernels"
  VERBATIM)
runout_module(opencl
  SOURCES opencl/runtime.cpp opencl/device.cpp opencl/lattice_fluid.cpp opencl/fluid_backend.cpp
          opencl/device_grains.cpp opencl/grain_list.cpp opencl/device_stepper.cpp "${RUNOUT_KERNELS_CPP}"
  DEPS core lbm dem coupling
  LIBS ${CMAKE_DL_LIBS})

runout_module(scenario
  SOURCES scenario/cavity.cpp scenario/drive.cpp scenario/poiseuille.cpp scenario/taylor_green.cpp
          scenario/validation.cpp scenario/cylinder.cpp scenario/permeability.cpp scenario/collapse.cpp scenario/dem_cases.cpp
          scenario/repose.cpp scenario/bench_cases.cpp
          scenario/submerged.cpp scenario/tank.cpp scenario/plan.cpp scenario/spec.cpp scenario/frames.cpp scenario/observe.cpp
  DEPS core lbm dem coupling setup analysis snapshot opencl)
# the only module that sees HDF5; the run directory's files (run.h5, summary.json: the latter
# holds the study's metrics, hence analysis)
runout_module(io
  SOURCES io/files.cpp io/h5.cpp io/run_file.cpp io/frame_writer.cpp io/run_summary.cpp
  DEPS core snapshot analysis
  LIBS nlohmann_json::nlohmann_json PkgConfig::HDF5 Threads::Threads)

# shaders/ and assets/ are embedded into the render library at build time (render/assets.hpp)
set(RUNOUT_EMBEDDED
  shaders/field.vert shaders/field.frag shaders/disc.vert shaders/disc.frag
  shaders/overlay.vert shaders/overlay.frag
  assets/colormaps/viridis.csv assets/colormaps/rdbu.csv)
set(RUNOUT_EMBEDDED_CPP "${CMAKE_BINARY_DIR}/generated/render_assets.cpp")
list(TRANSFORM RUNOUT_EMBEDDED PREPEND "${PROJECT_SOURCE_DIR}/" OUTPUT_VARIABLE RUNOUT_EMBEDDED_ABS)
add_custom_command(
  OUTPUT "${RUNOUT_EMBEDDED_CPP}"
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DOUT=${RUNOUT_EMBEDDED_CPP}
          "-DFILES=${RUNOUT_EMBEDDED}" -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${RUNOUT_EMBEDDED_ABS} ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding shaders and colormaps"
  VERBATIM)
runout_module(render
  SOURCES render/gl.cpp render/context_osmesa.cpp render/style.cpp
          render/renderer.cpp render/overlays.cpp render/draw_lists.cpp render/frames.cpp render/recorder.cpp "${RUNOUT_EMBEDDED_CPP}"
  DEPS core snapshot
  LIBS PkgConfig::OSMESA PkgConfig::IMGUI PkgConfig::STB Threads::Threads)

# the window context: a separate library so the headless test binaries link neither GLFW nor X11
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
add_library(runout_render_glfw STATIC render/context_glfw.cpp)
target_link_libraries(runout_render_glfw PUBLIC runout_render PkgConfig::GLFW3)
runout_include_view(runout_render_glfw render_glfw render)


# parameter sweeps: the cases of a sweep file, running them (child processes, ranks, SLURM)
# and gathering their results
runout_module(sweep
  SOURCES sweep/plan.cpp sweep/run.cpp
  DEPS core setup scenario io
  LIBS nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)

# the executable links the window library too: libglfw needs only libX11 at load time and
# loads libGL itself (dlopen) when `runout gui` opens a window, so the headless commands
# still never load libGL (tests: no_libgl_runout, no_libgl_loaded_run)
runout_module(app
  SOURCES app/cli.cpp app/cmd_validate.cpp app/cmd_bench.cpp app/cmd_run.cpp app/bandwidth.cpp
          app/bench_render.cpp app/cmd_analyze.cpp app/cmd_render.cpp app/cmd_gui.cpp app/gui_lane.cpp app/gui_replay.cpp app/gui_panels.cpp
          app/gui_backend.cpp app/cmd_sweep.cpp app/cmd_devices.cpp
  DEPS core lbm dem setup analysis scenario io snapshot render sweep opencl
  LIBS CLI11::CLI11 OpenMP::OpenMP_CXX runout_render_glfw)

add_executable(runout app/main.cpp)
target_link_libraries(runout PRIVATE runout_app)
runout_include_view(runout exe_runout app)
set_target_properties(runout PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
