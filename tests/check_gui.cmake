# `runout gui` under a virtual X server: 60 window frames, then a screenshot of the whole
# window that must have the window's size and not be blank. Also prints the window's rate.
file(REMOVE "${PNG}")
execute_process(COMMAND "${XVFB_RUN}" -a -s "-screen 0 1920x1080x24" "${RUNOUT}" gui "${CONFIG}"
                        --exit-after-frames 60 --screenshot "${PNG}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "runout gui: exit ${rc}: ${err}")
endif()
if(NOT EXISTS "${PNG}")
  message(FATAL_ERROR "no screenshot ${PNG}: ${err}")
endif()
execute_process(COMMAND "${CHECK_PNG}" "${PNG}" 1600 900 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "screenshot check failed: ${err}")
endif()
