include(GoogleTest)

# tests/support: helpers shared by every test program (chi-square, image comparison, ...).
file(GLOB support_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
list(REMOVE_ITEM support_srcs ${CMAKE_CURRENT_SOURCE_DIR}/support/scenes.cpp)
add_library(vitrail_test_support STATIC ${support_srcs})
target_include_directories(vitrail_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(vitrail_test_support PUBLIC vitrail_core GTest::gtest)
target_compile_definitions(vitrail_test_support PRIVATE
  VITRAIL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  VITRAIL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  VITRAIL_EXE="$<TARGET_FILE:vitrail>"
  VITRAIL_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
# Scene builders (support/scenes.h) for the tests of scene, render, photon and ddm code.
add_library(vitrail_test_scenes STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/scenes.cpp)
target_link_libraries(vitrail_test_scenes PUBLIC vitrail_scene vitrail_test_support)

# tests/<domain>/*_test.cpp -> one program vitrail_<domain>_tests linked to vitrail_<domain>.
file(GLOB domains RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(domain ${domains})
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${domain} OR domain STREQUAL "support"
     OR domain STREQUAL "data" OR domain STREQUAL "cli")
    continue()
  endif()
  file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${domain}/*_test.cpp)
  if(NOT test_srcs)
    continue()
  endif()
  add_executable(vitrail_${domain}_tests ${test_srcs})
  set(lib vitrail_${domain})
  if(NOT TARGET ${lib})
    set(lib vitrail_render)
  endif()
  if(lib STREQUAL "vitrail_scene" OR lib STREQUAL "vitrail_render" OR lib STREQUAL "vitrail_ddm" OR lib STREQUAL "vitrail_analysis")
    list(APPEND lib vitrail_test_scenes)
  endif()
  target_link_libraries(vitrail_${domain}_tests PRIVATE ${lib} vitrail_test_support GTest::gtest_main
                        vitrail_warnings vitrail_fp)
  # Labelled by domain (ctest -L), e.g. for the ThreadSanitizer subset of scripts/tsan.sh.
  gtest_discover_tests(vitrail_${domain}_tests WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${domain})
endforeach()

# tests/cli/*_test.cpp: end-to-end tests of the executable, one program per file.
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cpp)
foreach(src ${cli_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(vitrail_cli_${name} ${src})
  target_link_libraries(vitrail_cli_${name} PRIVATE vitrail_render vitrail_io vitrail_test_support GTest::gtest_main
                        vitrail_warnings)
  add_dependencies(vitrail_cli_${name} vitrail)
  gtest_discover_tests(vitrail_cli_${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS cli_${name})
endforeach()
