# radbake::mesh: scene loading (JSON, OBJ/MTL, PLY, OFF, glTF), materials, patches, sampling,
# and the vocabulary every layer shares (math, errors, images and their files).
file(GLOB mesh_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER mesh_sources EXCLUDE REGEX "/(repair|contacts|coplanar|lscm)\\.cpp$")
add_library(radbake_mesh STATIC ${mesh_sources})
add_library(radbake::mesh ALIAS radbake_mesh)
target_include_directories(radbake_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radbake_mesh
  PUBLIC Eigen3::Eigen
  PRIVATE OpenMeshCore OpenMeshTools nlohmann_json::nlohmann_json TBB::tbb TinyGLTF::TinyGLTF
          OpenEXR::OpenEXR Imath::Imath PkgConfig::STB)
# GCC 12 warns falsely inside OpenMesh's colour properties at -O2 (DEPS.md pitfall 5).
target_compile_options(radbake_mesh PRIVATE -Wno-maybe-uninitialized)

# CGAL is slow to compile: it lives in repair.cpp, contacts.cpp, coplanar.cpp and lscm.cpp
# alone, behind their headers. LSCM solves its sparse system with Eigen (CGAL_EIGEN3_ENABLED).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/repair.cpp)
  add_library(radbake_mesh_cgal OBJECT repair.cpp contacts.cpp coplanar.cpp lscm.cpp)
  target_compile_definitions(radbake_mesh_cgal PRIVATE CGAL_EIGEN3_ENABLED)
  # Not a unity build: the four files declare CGAL types under the same names, and each is
  # already one large unit (1.7 GB of compiler memory).
  set_target_properties(radbake_mesh_cgal PROPERTIES UNITY_BUILD OFF)
  target_include_directories(radbake_mesh_cgal PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(radbake_mesh_cgal PRIVATE CGAL::CGAL Eigen3::Eigen TBB::tbb)
  target_link_libraries(radbake_mesh PRIVATE radbake_mesh_cgal CGAL::CGAL)
endif()
