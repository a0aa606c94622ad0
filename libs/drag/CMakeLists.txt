# Drag closures (docs/models/drag.md): stateless kernels, a name registry and the
# wurster-drag explorer. Standard library only.
add_library(wurster_drag STATIC
  src/kernels.cpp
  src/registry.cpp
  src/builtin_laws.cpp)
target_include_directories(wurster_drag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(wurster_drag PUBLIC cxx_std_20)
target_link_libraries(wurster_drag PRIVATE wurster_warnings)

# Drag explorer: table (CSV) and comparison plot (SVG) of the registered laws.
add_executable(wurster-drag tools/drag_explorer.cpp)
target_link_libraries(wurster-drag PRIVATE wurster_drag wurster_cli wurster_warnings)

add_executable(drag_tests tests/drag_tests.cpp)
target_link_libraries(drag_tests PRIVATE wurster_drag GTest::gtest_main wurster_warnings)
# The prefix lets `ctest -R drag` select these tests.
gtest_discover_tests(drag_tests TEST_PREFIX "drag.")

find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME drag_explorer
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_explorer.py
            $<TARGET_FILE:wurster-drag> ${CMAKE_CURRENT_BINARY_DIR}/drag_explorer_out)
else()
  message(WARNING "python3 not found: the drag_explorer test is not added")
endif()
