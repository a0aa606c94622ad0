# Channels between coupler and nodes: ZeroMQ (private) and in-process implementations.
add_library(wurster_transport STATIC src/zmq_channel.cpp src/frames.cpp src/shared_segment.cpp
  src/inproc_channel.cpp src/keys.cpp)
target_include_directories(wurster_transport PUBLIC include)
target_link_libraries(wurster_transport
  PUBLIC wurster_proto
  PRIVATE wurster_messages cppzmq Threads::Threads wurster_warnings)

add_executable(transport_tests tests/transport_tests.cpp)
# The tests reach the private frame encoding too (src/frames.hpp).
target_include_directories(transport_tests PRIVATE src)
target_link_libraries(transport_tests PRIVATE wurster_transport wurster_messages cppzmq
  GTest::gtest_main Threads::Threads wurster_warnings)
gtest_discover_tests(transport_tests PROPERTIES TIMEOUT 60)
