# modules and their allowed edges (DESIGN.md section 2); lbm and dem never see each other
runout_module(core
  SOURCES core/config.cpp core/units.cpp core/log.cpp core/error.cpp
  LIBS tomlplusplus::tomlplusplus Eigen3::Eigen)
runout_module(lbm
  SOURCES lbm/fluid.cpp lbm/geometry.cpp
  DEPS core
  LIBS OpenMP::OpenMP_CXX)
runout_module(dem
  SOURCES dem/dem.cpp
  DEPS core
  LIBS OpenMP::OpenMP_CXX)
runout_module(setup
  SOURCES setup/column.cpp
  DEPS core dem)
# pure functions of grain arrays: sees only core
runout_module(analysis
  SOURCES analysis/runout.cpp
  DEPS core)
runout_module(coupling
  SOURCES coupling/coupled.cpp
  DEPS core lbm dem)
runout_module(scenario
  SOURCES scenario/cavity.cpp scenario/poiseuille.cpp scenario/taylor_green.cpp
          scenario/validation.cpp scenario/cylinder.cpp scenario/collapse.cpp scenario/dem_cases.cpp
          scenario/submerged.cpp
  DEPS core lbm dem coupling setup analysis)
runout_module(io
  SOURCES io/files.cpp
  DEPS core
  LIBS nlohmann_json::nlohmann_json)
runout_module(app
  SOURCES app/cli.cpp app/cmd_validate.cpp app/cmd_bench.cpp app/cmd_run.cpp app/bandwidth.cpp
  DEPS core lbm dem setup analysis scenario io
  LIBS CLI11::CLI11 OpenMP::OpenMP_CXX)

add_executable(runout app/main.cpp)
target_link_libraries(runout PRIVATE runout_app)
runout_include_view(runout exe_runout app)
set_target_properties(runout PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
