cmake_minimum_required(VERSION 3.25)
project(radbake VERSION 0.1.0 DESCRIPTION "Radiosity and global-illumination bake" LANGUAGES C CXX)  # C: VTK finds MPI through it

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra -Wpedantic)
# No code reads errno after a math call; without this GCC guards every sqrt with a branch to
# libm's errno path. Results are the same bits (sqrt is correctly rounded either way).
add_compile_options(-fno-math-errno)
# Never fuse a multiply and an add: the loops compiled for AVX2 and AVX-512 beside x86-64's
# baseline (target_clones in whitted/) then give the same bits as the baseline, which has no FMA.
add_compile_options(-ffp-contract=off)

# Dependencies, all from Debian's packages (scripts/install-deps.sh). CONFIG mode everywhere and
# CGAL last: its find module appends its own FindOpenMesh/FindEigen3/FindTBB to CMAKE_MODULE_PATH.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED CONFIG)
find_package(embree 3 REQUIRED)
find_package(OpenMesh REQUIRED CONFIG)
find_package(OpenEXR 3 REQUIRED CONFIG)
find_package(Imath 3 REQUIRED CONFIG)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor IOXML IOImage ImagingCore RenderingCore RenderingOpenGL2
  RenderingFreeType RenderingAnnotation RenderingContext2D RenderingContextOpenGL2 InteractionStyle
  ChartsCore ViewsContext2D)
find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(TinyGLTF REQUIRED CONFIG)
find_package(ZLIB REQUIRED)  # radbake view inflates a .vtp's zlib blocks to check them
# CTest before CGAL: CGAL_add_test.cmake declares BUILD_TESTING OFF when nobody has yet.
include(CTest)
find_package(CGAL 5.5 REQUIRED)

# Instrumented builds, each in its own folder (docs/fuzzing.md): RADBAKE_FUZZ (clang, libFuzzer
# harnesses in tests/fuzz, scripts/fuzz.sh) and RADBAKE_SANITIZE (the test suite under ASan and
# UBSan, scripts/test.sh --sanitize). Both make every sanitizer report fatal.
option(RADBAKE_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang only)" OFF)
option(RADBAKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer, -O1 -g1" OFF)
if(RADBAKE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RADBAKE_FUZZ needs clang (CC=clang-14 CXX=clang++-14; scripts/fuzz.sh)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=address,undefined)
elseif(RADBAKE_SANITIZE)
  # -g1: line tables and function names for the reports' stacks, without the full debug
  # information that made this build take most of CI's time. UBSan's null and alignment checks
  # are left out here (not in the fuzz build): with GCC at -O1 they nearly doubled the compile
  # time, and a null dereference still stops the run as ASan's SEGV report (docs/fuzzing.md).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,alignment
                      -fno-sanitize-recover=all -fno-omit-frame-pointer -g1 -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

# The libraries are compiled as unity builds: up to 8 of their sources in one translation unit,
# which parses and instantiates the headers they share (Eigen, CLI11, nlohmann::json) once
# instead of once per file. Four tools/ commands compiled 2.5 times faster as one unit than
# apart, under the sanitized build's flags. A file's names in its anonymous namespace must
# therefore differ from the other files' of its library. -DRADBAKE_UNITY_BUILD=OFF compiles one
# unit per file (quicker rebuilds while editing one source). The CGAL sources opt out
# (mesh/CMakeLists.txt), and test programs have one source each.
option(RADBAKE_UNITY_BUILD "Compile the libraries as unity builds of up to 8 sources" ON)
set(CMAKE_UNITY_BUILD ${RADBAKE_UNITY_BUILD})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
if(RADBAKE_UNITY_BUILD)
  # GCC warns of a class whose member's type is in an anonymous namespace unless both are in
  # the main file; in a unity build the main file is CMake's generated one, never the source.
  add_compile_options(-Wno-subobject-linkage)
endif()
add_subdirectory(mesh)
add_subdirectory(radiosity)
add_subdirectory(whitted)
add_subdirectory(tools)
set(CMAKE_UNITY_BUILD OFF)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(RADBAKE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

option(RADBAKE_BENCHMARKS "Build the Google Benchmark programs in tools/bench" ON)
if(RADBAKE_BENCHMARKS)
  find_package(benchmark REQUIRED CONFIG)
  add_subdirectory(tools/bench)
endif()
