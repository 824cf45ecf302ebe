# `cmake --install` to a temporary prefix, and a consumer project using find_package(strapcal).
# Not under the sanitizers: the installed libraries would then need the consumer to link them.
if(NOT SC_SANITIZE)
  add_test(NAME install.find_package
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run.sh ${CMAKE_BINARY_DIR} ${CMAKE_C_COMPILER}
                   ${CMAKE_GENERATOR})
  set_tests_properties(install.find_package PROPERTIES LABELS "install" TIMEOUT 300)
endif()
