# libFuzzer harnesses, one per reader (docs/fuzzing.md). Built only with -DRADBAKE_FUZZ=ON and
# clang (scripts/fuzz.sh configures build-fuzz/ so); every project source is compiled with
# -fsanitize=fuzzer-no-link,address,undefined by the root CMakeLists.txt.
# Readers that need all of radbake::mesh (load_scene and the model readers).
foreach(target scene obj ply off gltf)
  add_executable(fuzz_${target} ${target}_fuzz.cpp)
  target_link_libraries(fuzz_${target} PRIVATE radbake::mesh)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endforeach()

# bake.bin's reader without the rest of radbake::radiosity (Embree, VTK).
add_executable(fuzz_bake bake_fuzz.cpp ${PROJECT_SOURCE_DIR}/radiosity/bake_file.cpp)
target_link_libraries(fuzz_bake PRIVATE radbake::mesh)
target_link_options(fuzz_bake PRIVATE -fsanitize=fuzzer)
set_target_properties(fuzz_bake PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# stb_image's stbi__getn calls memcpy(NULL, ..., 0) for a PNG whose first IDAT chunk is empty
# (UBSan: null pointer passed as argument 1): harmless, and in stb, not in radbake, which uses
# Debian's prebuilt libstb.so in its other builds. That one check is off for stb's sources.
set_source_files_properties(stb_implementation.cpp PROPERTIES
                            COMPILE_OPTIONS -fno-sanitize=nonnull-attribute)

# Readers that stand alone: built from their own sources, so they need not wait for the rest.
# stb comes from its header-only sources (stb_implementation.cpp), instrumented like radbake's.
foreach(target exr png)
  add_executable(fuzz_${target} ${target}_fuzz.cpp stb_implementation.cpp
                                ${PROJECT_SOURCE_DIR}/mesh/image.cpp
                                ${PROJECT_SOURCE_DIR}/mesh/atomic_file.cpp)
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR} ${STB_INCLUDE_DIRS})
  target_link_libraries(fuzz_${target} PRIVATE Eigen3::Eigen OpenEXR::OpenEXR Imath::Imath)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endforeach()

# The .vtp check alone, without the rest of the viewer (and its OpenGL).
add_executable(fuzz_vtp vtp_fuzz.cpp ${PROJECT_SOURCE_DIR}/tools/view/vtp_check.cpp)
target_include_directories(fuzz_vtp PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_vtp PRIVATE ZLIB::ZLIB VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
target_link_options(fuzz_vtp PRIVATE -fsanitize=fuzzer)
set_target_properties(fuzz_vtp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
vtk_module_autoinit(TARGETS fuzz_vtp MODULES VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
