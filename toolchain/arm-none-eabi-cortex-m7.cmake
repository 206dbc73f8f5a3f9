# Cross build for an Arm Cortex-M7 (e.g. the QEMU board mps2-an500). Used by the `cross-m7` preset.
set(BOOGIE_MCU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
