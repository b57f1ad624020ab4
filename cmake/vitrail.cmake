# Warnings and floating-point rules for vitrail's own targets only.
add_library(vitrail_warnings INTERFACE)
target_compile_options(vitrail_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)
# Determinism (docs/architecture.md): no fast-math, no FMA contraction that could differ
# between code paths, so one binary gives the same bits whatever the schedule.
add_library(vitrail_fp INTERFACE)
target_compile_options(vitrail_fp INTERFACE -ffp-contract=off -fno-fast-math)
# Sanitizers and fuzzing (README "Fuzzing and sanitizers"): every target of the project is
# instrumented (the Debian libraries are not). Any report ends the program (no recovery), so a
# finding fails its test. VITRAIL_FUZZ adds libFuzzer's coverage instrumentation
# (fuzzer-no-link) to the same build, so one ASan + UBSan build serves the tests and fuzz/.
set(vitrail_sanitizers "")
if(VITRAIL_SANITIZE)
  list(APPEND vitrail_sanitizers address undefined)
endif()
if(VITRAIL_SANITIZE_THREAD)
  if(VITRAIL_SANITIZE)
    message(FATAL_ERROR "VITRAIL_SANITIZE and VITRAIL_SANITIZE_THREAD exclude each other: use two build folders")
  endif()
  list(APPEND vitrail_sanitizers thread)
endif()
if(VITRAIL_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "VITRAIL_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
if(vitrail_sanitizers)
  list(JOIN vitrail_sanitizers "," vitrail_sanitize_list)
  add_compile_options(-fsanitize=${vitrail_sanitize_list} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${vitrail_sanitize_list} -fno-sanitize-recover=all)
endif()
if(VITRAIL_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# vitrail_add_domain(NAME DEPS ...): one static library per folder src/vitrail/NAME.
function(vitrail_add_domain name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT srcs)
    set(srcs ${PROJECT_SOURCE_DIR}/cmake/empty.cpp)
  endif()
  add_library(vitrail_${name} STATIC ${srcs})
  target_include_directories(vitrail_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(vitrail_${name} PUBLIC ${ARG_DEPS} PRIVATE vitrail_warnings vitrail_fp)
endfunction()
