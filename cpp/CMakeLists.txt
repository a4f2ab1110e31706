# The C++ core: no Python in it.  Sources are collected per area so that a new
# file in cpp/src/<area>/ joins the library without editing this list.
file(GLOB_RECURSE _tb_core_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(trainbridge_core STATIC ${_tb_core_sources})
set_target_properties(trainbridge_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(trainbridge_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(trainbridge_core
  PUBLIC Eigen3::Eigen CHOLMOD::CHOLMOD
  PRIVATE Spectra::Spectra OpenMP::OpenMP_CXX)
trainbridge_warnings(trainbridge_core)
# Eigen must not spawn its own threads inside our kernels.
target_compile_definitions(trainbridge_core PUBLIC EIGEN_DONT_PARALLELIZE)

if(TRAINBRIDGE_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
