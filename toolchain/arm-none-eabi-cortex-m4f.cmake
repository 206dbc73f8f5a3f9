# Cross build for an Arm Cortex-M4F (e.g. the QEMU board mps2-an386). Used by the `cross-m4` preset.
set(BOOGIE_MCU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
