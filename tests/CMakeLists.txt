# One GoogleTest program per tests/<layer>/<name>_test.cpp, mirroring the source tree, labelled
# with its layer; programs named *_slow_test.cpp (more than a few seconds) are labelled
# <layer>_slow instead. The viewer's tests need an X server: the README's test command runs ctest
# under xvfb-run.
include(GoogleTest)
file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# The sanitized suite (scripts/test.sh --sanitize) runs without the slow tests: not built there.
if(RADBAKE_SANITIZE)
  list(FILTER test_sources EXCLUDE REGEX "_slow_test\\.cpp$")
endif()
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(layer ${dir} NAME)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE radbake_cli GTest::gtest_main
                                        OpenEXR::OpenEXR TinyGLTF::TinyGLTF ${VTK_LIBRARIES})
  target_compile_definitions(${name} PRIVATE
    RADBAKE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    RADBAKE_BINARY="$<TARGET_FILE:radbake>"
    RADBAKE_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp/${name}")
  add_dependencies(${name} radbake)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${layer})
  vtk_module_autoinit(TARGETS ${name} MODULES ${VTK_LIBRARIES})
  # One label per test (the discovery script cannot carry a list): the layer, or <layer>_slow.
  # ctest -L takes a regular expression, so -L slow and -L whitted both match whitted_slow.
  set(label ${layer})
  if(name MATCHES "_slow_test$")
    set(label ${layer}_slow)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label})
endforeach()

# House style: every C++ file as .clang-format says (scripts/check-format.sh).
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  add_test(NAME format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
  set_tests_properties(format PROPERTIES LABELS format)
endif()
