# The radbake CLI: each subcommand in its own <name>_command.cpp parses options and calls the
# libraries. VTK rendering (view, plots) is the radbake_view library in tools/view.
file(GLOB view_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/view/*.cpp)
add_library(radbake_view STATIC ${view_sources} ${CMAKE_CURRENT_SOURCE_DIR}/progress_bar.cpp)
target_include_directories(radbake_view PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radbake_view PUBLIC radbake::whitted PRIVATE ${VTK_LIBRARIES} ZLIB::ZLIB)
# Without autoinit VTK crashes at run time when it creates a render window (DEPS.md).
vtk_module_autoinit(TARGETS radbake_view MODULES ${VTK_LIBRARIES})

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER cli_sources EXCLUDE REGEX "/(main|progress_bar)\\.cpp$")
add_library(radbake_cli STATIC ${cli_sources})
target_include_directories(radbake_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radbake_cli
  PUBLIC radbake_view radbake::whitted CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)

add_executable(radbake main.cpp)
target_link_libraries(radbake PRIVATE radbake_cli)
set_target_properties(radbake PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
