# VM stage (label vm): real kernel paths — SocketCAN vcan + CAN_ISOTP, i2c-dev + i2c-stub,
# libgpiod error handling — interop with udsoncan and the Python DroneCAN stack, in a
# virtme-ng VM (tests/vm/run.sh).
add_executable(vm_i2c_replay ${CMAKE_CURRENT_LIST_DIR}/vm_i2c_replay.cpp)
target_link_libraries(vm_i2c_replay PRIVATE sc_host)
sc_host_target(vm_i2c_replay)
add_test(NAME vm.kernel_transports
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run.sh ${CMAKE_BINARY_DIR})
set_tests_properties(vm.kernel_transports PROPERTIES LABELS "vm" TIMEOUT 1500 SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE)
# The DroneCAN node against the Python DroneCAN stack (tests/vm/guest_dronecan.sh,
# dronecan_interop.py); prints BENCH dronecan_rawimu_max_rate_hz.
add_test(NAME vm.dronecan_interop
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run.sh ${CMAKE_BINARY_DIR} guest_dronecan.sh)
set_tests_properties(vm.dronecan_interop PROPERTIES LABELS "vm" TIMEOUT 1500 SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE)
