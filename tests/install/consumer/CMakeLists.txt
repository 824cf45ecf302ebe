# A firmware project of someone else's: finds the installed strapcal package and links the core.
cmake_minimum_required(VERSION 3.25)
project(sc_consumer LANGUAGES C)
find_package(strapcal 0.1 REQUIRED)
add_executable(consumer main.c)
target_link_libraries(consumer PRIVATE strapcal::sc_fw_core)
