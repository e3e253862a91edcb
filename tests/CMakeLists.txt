# One GoogleTest program per layer, tests/<layer>/*_test.cpp, and one for the layer's slow tests
# (*_slow_test.cpp, more than a few seconds each) labelled <layer>_slow instead of <layer>. One
# program per layer rather than per file: linking 77 programs against VTK, CGAL and Embree took
# a fifth of the test build, and a third in the sanitized build. The viewer's tests need an X
# server: the README's test command runs ctest under xvfb-run.
include(GoogleTest)
file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# The sanitized suite (scripts/test.sh --sanitize) runs without the slow tests: not built there.
if(RADBAKE_SANITIZE)
  list(FILTER test_sources EXCLUDE REGEX "_slow_test\\.cpp$")
endif()
# A test program's own code is set-up and checks; the hot loops are in the libraries, built at
# the build type's level. Test programs are compiled at -O1, which cut their build time by a
# quarter. In the sanitized build they are not instrumented themselves (the libraries and the
# radbake they run are): instrumenting them doubled that build's test half (docs/fuzzing.md).
if(RADBAKE_SANITIZE)
  set(test_compile_options -O1 -fno-sanitize=all)
else()
  set(test_compile_options -O1)
endif()
set(test_programs "")
foreach(src ${test_sources})
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(layer ${dir} NAME)
  if(src MATCHES "_slow_test\\.cpp$")
    set(name ${layer}_slow_tests)
  else()
    set(name ${layer}_tests)
  endif()
  if(NOT name IN_LIST test_programs)
    list(APPEND test_programs ${name})
    set(${name}_layer ${layer})
  endif()
  list(APPEND ${name}_sources ${src})
endforeach()
foreach(name ${test_programs})
  set(layer ${${name}_layer})
  add_executable(${name} ${${name}_sources})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${test_compile_options})
  target_link_libraries(${name} PRIVATE radbake_cli GTest::gtest_main
                                        OpenEXR::OpenEXR TinyGLTF::TinyGLTF ${VTK_LIBRARIES})
  target_compile_definitions(${name} PRIVATE
    RADBAKE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    RADBAKE_BINARY="$<TARGET_FILE:radbake>"
    RADBAKE_TEST_TMP_ROOT="${CMAKE_CURRENT_BINARY_DIR}/tmp"
    $<$<BOOL:${RADBAKE_SANITIZE}>:RADBAKE_SANITIZED_TESTS>)
  add_dependencies(${name} radbake)
  # One precompiled header for every test program (the first builds it): a fifth of each
  # source's compile time. Their flags and definitions must therefore stay identical.
  if(NOT DEFINED first_test)
    set(first_test ${name})
    target_precompile_headers(${name} PRIVATE precompiled.h)
  else()
    target_precompile_headers(${name} REUSE_FROM ${first_test})
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${layer})
  vtk_module_autoinit(TARGETS ${name} MODULES ${VTK_LIBRARIES})
  # One label per test (the discovery script cannot carry a list): the layer, or <layer>_slow.
  # ctest -L takes a regular expression, so -L slow and -L whitted both match whitted_slow.
  # Slow tests also get a higher COST: a parallel ctest starts them first, so that a long one
  # does not run alone at the end of a clean clone's first run (ctest has no timings yet then).
  set(label ${layer})
  set(cost 1)
  if(name MATCHES "_slow_tests$")
    set(label ${layer}_slow)
    set(cost 10)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label} COST ${cost})
endforeach()

# House style: every C++ file as .clang-format says (scripts/check-format.sh).
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  add_test(NAME format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
  set_tests_properties(format PROPERTIES LABELS format)
endif()
