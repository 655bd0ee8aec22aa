find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB AFFORDPCL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# synthetic.cpp: scenes with known ground truth shared by all test files.
add_executable(affordpcl_tests ${AFFORDPCL_TEST_SOURCES} synthetic.cpp)
target_link_libraries(affordpcl_tests PRIVATE affordpcl_core GTest::gtest_main)
target_compile_options(affordpcl_tests PRIVATE -Wall -Wextra -Wno-unused-parameter)
gtest_discover_tests(affordpcl_tests DISCOVERY_TIMEOUT 60)
