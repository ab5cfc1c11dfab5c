# One CMake target per module (DESIGN.md section 2). Each target sees, through its include
# path, only the headers of the modules it is allowed to depend on: the build directory holds
# one folder per target with symbolic links to exactly those modules, so an include across a
# module wall does not compile.

set(RUNOUT_MODINC "${CMAKE_BINARY_DIR}/modinc")

# runout_module_closure(OUT MODULE...): MODULE plus everything its deps reach
function(runout_module_closure out)
  set(todo ${ARGN})
  set(seen "")
  while(todo)
    list(POP_FRONT todo m)
    if(NOT m IN_LIST seen)
      list(APPEND seen ${m})
      get_property(d GLOBAL PROPERTY RUNOUT_DEPS_${m})
      list(APPEND todo ${d})
    endif()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

# runout_include_view(TARGET NAME MODULE...): give TARGET an include folder holding the
# listed modules (and what they reach) and nothing else
function(runout_include_view target name)
  runout_module_closure(mods ${ARGN})
  set(dir "${RUNOUT_MODINC}/${name}")
  file(REMOVE_RECURSE "${dir}")
  file(MAKE_DIRECTORY "${dir}")
  foreach(m ${mods})
    file(CREATE_LINK "${PROJECT_SOURCE_DIR}/src/${m}" "${dir}/${m}" SYMBOLIC)
  endforeach()
  target_include_directories(${target} PRIVATE "${dir}")
endfunction()

# runout_module(NAME SOURCES s... DEPS m... LIBS l...)
function(runout_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS;LIBS" ${ARGN})
  set_property(GLOBAL PROPERTY RUNOUT_DEPS_${name} ${M_DEPS})
  add_library(runout_${name} STATIC ${M_SOURCES})
  foreach(d ${M_DEPS})
    target_link_libraries(runout_${name} PUBLIC runout_${d})
  endforeach()
  if(M_LIBS)
    target_link_libraries(runout_${name} PUBLIC ${M_LIBS})
  endif()
  runout_include_view(runout_${name} ${name} ${name})
endfunction()
