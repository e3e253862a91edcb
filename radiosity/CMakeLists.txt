# radbake::radiosity: Embree ray queries, form factors, solvers, bake writers (glTF: tinygltf).
file(GLOB radiosity_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(radbake_radiosity STATIC ${radiosity_sources})
add_library(radbake::radiosity ALIAS radbake_radiosity)
target_link_libraries(radbake_radiosity
  PUBLIC radbake::mesh
  PRIVATE embree TBB::tbb nlohmann_json::nlohmann_json
          VTK::CommonCore VTK::CommonDataModel VTK::IOXML TinyGLTF::TinyGLTF)
