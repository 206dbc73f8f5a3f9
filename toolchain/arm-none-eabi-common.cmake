# What every arm-none-eabi toolchain file of Boogie shares: Debian's gcc-arm-none-eabi and
# newlib, the C++ rules of the portable core, dead-code removal. The including file sets
# BOOGIE_MCU_FLAGS (CPU and FPU) first.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CMAKE_C_FLAGS_INIT "${BOOGIE_MCU_FLAGS} -ffunction-sections -fdata-sections")
# -fno-math-errno: sqrtf is then one VSQRT (the core never takes the root of a negative number).
set(CMAKE_CXX_FLAGS_INIT
    "${BOOGIE_MCU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -fno-math-errno")

set(CMAKE_EXE_LINKER_FLAGS_INIT "${BOOGIE_MCU_FLAGS} -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
