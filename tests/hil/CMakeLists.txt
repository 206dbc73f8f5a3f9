# Hardware in the loop: the lock-step walk over real kernel SocketCAN (vcan) in a QEMU VM.
# The release build only: the sanitized binary would need its runtime in the VM and runs 10x slower
# under TCG.
add_test(NAME Hil.WalkOverVcanInAVmMatchesEveryOtherPath
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.py $<TARGET_FILE:boogie> ${CMAKE_CURRENT_BINARY_DIR}/vm)
# COST: the longest test (about 140 s on one core) starts first, so that the other tests run on the
# second core beside it rather than after it (a clean CI has no timing data of its own).
set_tests_properties(Hil.WalkOverVcanInAVmMatchesEveryOtherPath PROPERTIES LABELS hil TIMEOUT 1200 COST 1000)
