# `cmake --install BUILD --prefix P`: the tool and the device simulator (bin/, host builds), their
# documentation (share/doc/strapcal: README, docs/*.md and every command's --help text), and the
# model and firmware core as a CMake package, for another firmware project:
#   find_package(strapcal REQUIRED)
#   target_link_libraries(fw PRIVATE strapcal::sc_fw_core)   # brings strapcal::sc_common
# The libraries are those of the build installed (x86-64 for the host preset, the Cortex-M4 ones
# for the cortex-m4 preset).
include(CMakePackageConfigHelpers)
install(TARGETS sc_common sc_fw_core EXPORT strapcalTargets ARCHIVE DESTINATION lib)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/common/include/ ${PROJECT_SOURCE_DIR}/firmware/core/include/
        DESTINATION include FILES_MATCHING PATTERN "*.h")
install(EXPORT strapcalTargets NAMESPACE strapcal:: DESTINATION lib/cmake/strapcal)
file(WRITE ${CMAKE_BINARY_DIR}/strapcalConfig.cmake.in
     "@PACKAGE_INIT@\ninclude(\"\${CMAKE_CURRENT_LIST_DIR}/strapcalTargets.cmake\")\n"
     "check_required_components(strapcal)\n")
configure_package_config_file(${CMAKE_BINARY_DIR}/strapcalConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/strapcalConfig.cmake
                              INSTALL_DESTINATION lib/cmake/strapcal)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/strapcalConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/strapcalConfig.cmake ${CMAKE_BINARY_DIR}/strapcalConfigVersion.cmake
        DESTINATION lib/cmake/strapcal)
file(GLOB SC_DOCS ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${SC_DOCS} DESTINATION share/doc/strapcal)
