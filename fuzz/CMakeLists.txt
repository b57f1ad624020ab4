# libFuzzer targets (README "Fuzzing and sanitizers"; scripts/fuzz.sh runs them): one program
# per reader, build/fuzz/fuzz_<name>, seeds in fuzz/corpus/<name>/, dictionaries in fuzz/dict/.
add_library(vitrail_fuzz_common STATIC common.cpp)
target_include_directories(vitrail_fuzz_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vitrail_fuzz_common PUBLIC vitrail_core PRIVATE vitrail_warnings)
target_compile_definitions(vitrail_fuzz_common PRIVATE VITRAIL_FUZZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_custom_target(vitrail_fuzzers)
function(vitrail_add_fuzzer name src)
  add_executable(fuzz_${name} ${src})
  target_link_libraries(fuzz_${name} PRIVATE vitrail_fuzz_common ${ARGN} vitrail_warnings vitrail_fp)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  add_dependencies(vitrail_fuzzers fuzz_${name})
endfunction()

vitrail_add_fuzzer(time fuzz_time.cpp vitrail_sun)
vitrail_add_fuzzer(spectrum_csv fuzz_spectrum_csv.cpp vitrail_optics)
vitrail_add_fuzzer(ior_yaml fuzz_ior_yaml.cpp vitrail_optics)
vitrail_add_fuzzer(scene_json fuzz_scene_json.cpp vitrail_scene)
vitrail_add_fuzzer(partition fuzz_partition.cpp vitrail_ddm)
vitrail_add_fuzzer(mhdri fuzz_mhdri.cpp vitrail_io)
vitrail_add_fuzzer(photon_file fuzz_photon_file.cpp vitrail_render)
# The mesh import path, one program per extension (Assimp picks its reader by extension).
foreach(ext obj ply gltf glb stl)
  vitrail_add_fuzzer(mesh_${ext} fuzz_mesh.cpp vitrail_io)
  target_compile_definitions(fuzz_mesh_${ext} PRIVATE VITRAIL_FUZZ_MESH_EXT=".${ext}")
endforeach()
