# cmake -DCXX=... -DFLAGS=... -DSOURCE=... -DOUT=... -P expect_link_failure.cmake
# Succeeds only if linking SOURCE fails with an undefined __wrap_ reference.
separate_arguments(flag_list UNIX_COMMAND "${FLAGS}")
execute_process(COMMAND ${CXX} ${flag_list} ${SOURCE} -o ${OUT}
                RESULT_VARIABLE result ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(result EQUAL 0)
  message(FATAL_ERROR "link guard is broken: ${SOURCE} linked although it uses the heap")
endif()
if(NOT err MATCHES "undefined reference to `__wrap_")
  message(FATAL_ERROR "heap canary failed to link for another reason:\n${err}")
endif()
message(STATUS "link guard rejects heap use, as it should")
