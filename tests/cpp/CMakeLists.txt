find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB _tb_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
add_executable(trainbridge_tests ${_tb_test_sources})
target_link_libraries(trainbridge_tests PRIVATE trainbridge_core GTest::gtest_main)
target_include_directories(trainbridge_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
trainbridge_warnings(trainbridge_tests)
gtest_discover_tests(trainbridge_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1;OMP_THREAD_LIMIT=2")

# Allocation checks interpose malloc, so each lives in its own executable.
file(GLOB _tb_alloc_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/alloc_check_*.cpp")
foreach(_src ${_tb_alloc_sources})
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE trainbridge_core GTest::gtest_main)
  trainbridge_warnings(${_name})
  gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1;OMP_THREAD_LIMIT=2")
endforeach()
