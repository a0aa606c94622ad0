# Protocol helpers: version, names, validation of array lengths. No transport here.
add_library(wurster_messages STATIC src/protocol.cpp)
target_include_directories(wurster_messages PUBLIC include)
target_link_libraries(wurster_messages PUBLIC wurster_proto PRIVATE wurster_warnings)

add_executable(messages_tests tests/messages_tests.cpp)
target_link_libraries(messages_tests PRIVATE wurster_messages GTest::gtest_main wurster_warnings)
gtest_discover_tests(messages_tests)
