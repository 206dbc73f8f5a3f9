# cmake -DOBJDUMP=... -DIMAGE=... -P check_soft_double.cmake
# The Cortex-M4F has no double-precision FPU, so double arithmetic is a library call
# (__aeabi_d*). Fails if any function outside set-up code calls one: the tick must be free of it.
execute_process(COMMAND ${OBJDUMP} -d -C ${IMAGE} OUTPUT_VARIABLE asm RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "objdump failed on ${IMAGE}")
endif()
string(REPLACE "\n" ";" lines "${asm}")
set(current "")
set(offenders "")
foreach(line IN LISTS lines)
  if(line MATCHES "^[0-9a-f]+ <(.*)>:$")
    set(current "${CMAKE_MATCH_1}")
  elseif(line MATCHES "bl.*<__aeabi_[df]")
    if(line MATCHES "<__aeabi_d" OR line MATCHES "<__aeabi_f2d")
      # Allowed: constructors, validation and the default-lag helper (run once at set-up), conversions from
      # double, libm's double sqrt used by them, and the soft-float library itself.
      if(NOT current MATCHES "::(Cpg|Controller|Reflexes|PolicyRunner|ControlLaw|ModeMachine|HeadingHold|FirmwareRunner)(<[^(]*>)?\\(|StrideMap<.*>::from\\(|::aligned_lags\\(|::validate\\(|from_double<|::to_pattern\\(|::aligned_theta_hk_rad\\(|parse_policy_blob\\(|PdTable<.*>::from\\(|^sqrt$|^__ieee754|^__aeabi_")
        list(APPEND offenders "${current}")
      endif()
    endif()
  endif()
endforeach()
list(REMOVE_DUPLICATES offenders)
if(offenders)
  string(REPLACE ";" "\n  " list "${offenders}")
  message(FATAL_ERROR "double-precision library calls outside set-up code:\n  ${list}")
endif()
message(STATUS "no double arithmetic outside set-up code in ${IMAGE}")
