# radbake::whitted: cameras, the path tracer and the Whitted renderer, images and comparisons.
file(GLOB whitted_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(radbake_whitted STATIC ${whitted_sources})
add_library(radbake::whitted ALIAS radbake_whitted)
target_link_libraries(radbake_whitted
  PUBLIC radbake::radiosity
  PRIVATE TBB::tbb OpenEXR::OpenEXR Imath::Imath PkgConfig::STB nlohmann_json::nlohmann_json)
