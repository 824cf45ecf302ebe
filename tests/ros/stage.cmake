# ROS bag readers (rosbag2 .db3, MCAP): the bags are written and read back by rosbags and
# mcap-ros2-support in a venv in the build dir (exit 77 without PyPI outside CI, a failure under
# CI=true); the benchmark on a generated 100 MB MCAP (bench target only).
add_test(NAME ros.errors
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_ros.sh errors $<TARGET_FILE:strapcal>
                 ${CMAKE_BINARY_DIR}/ros_work)
set_tests_properties(ros.errors PROPERTIES LABELS "cli;logs;ros" TIMEOUT 600 SKIP_RETURN_CODE 77
                     RESOURCE_LOCK ros_work)
add_test(NAME ros.reference
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_ros.sh ref $<TARGET_FILE:strapcal>
                 ${CMAKE_BINARY_DIR}/ros_work)
set_tests_properties(ros.reference PROPERTIES LABELS "cli;logs;ros;slow" TIMEOUT 900
                     SKIP_RETURN_CODE 77 RESOURCE_LOCK ros_work)
add_test(NAME logs.device_id
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_ros.sh devid $<TARGET_FILE:strapcal>
                 ${CMAKE_BINARY_DIR}/ros_devid ${CMAKE_SOURCE_DIR}/tests/data/real)
set_tests_properties(logs.device_id PROPERTIES LABELS "cli;logs;export" TIMEOUT 600)
sc_add_bench(ros COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_ros.sh bench $<TARGET_FILE:strapcal>
             ${CMAKE_BINARY_DIR}/ros_bench DEPENDS strapcal)
