# Shared compile settings.

# Warnings are errors everywhere, with gcc (host, cortex-m4 presets) and clang (host-asan, fuzz);
# C is also -pedantic (ISO C99 only), and firmware and common check every implicit conversion.
set(SC_WARN_C -Wall -Wextra -Werror -pedantic -Wconversion -Wsign-conversion -Wshadow
    -Wstrict-prototypes -Wmissing-prototypes -Wundef)
set(SC_WARN_CXX -Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor)

if(SC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

# sc_embedded_target(tgt): C code that must also build for the MCU (common/, firmware/core).
function(sc_embedded_target tgt)
  target_compile_options(${tgt} PRIVATE $<$<COMPILE_LANGUAGE:C>:${SC_WARN_C}>)
  if(NOT CMAKE_CROSSCOMPILING)
    target_compile_options(${tgt} PRIVATE -fPIC)
  endif()
endfunction()

# sc_host_target(tgt): C++ host code.
function(sc_host_target tgt)
  target_compile_options(${tgt} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${SC_WARN_CXX}>
                                        $<$<COMPILE_LANGUAGE:C>:${SC_WARN_C}>)
endfunction()

# sc_add_bench(name COMMAND cmd...): a benchmark run by `cmake --build --preset X --target bench`.
function(sc_add_bench name)
  cmake_parse_arguments(B "" "" "COMMAND;DEPENDS" ${ARGN})
  add_custom_target(bench_${name} COMMAND ${B_COMMAND} DEPENDS ${B_DEPENDS}
                    WORKING_DIRECTORY ${CMAKE_BINARY_DIR} USES_TERMINAL VERBATIM)
  add_dependencies(bench bench_${name})
endfunction()
