find_package(doctest REQUIRED)

# One doctest binary per folder; each test file is one feature.
file(GLOB core_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(core_tests main.cpp ${core_test_sources})
target_link_libraries(core_tests PRIVATE wsmoe_core doctest::doctest wsmoe_flags)
target_include_directories(core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME core_tests COMMAND core_tests)
