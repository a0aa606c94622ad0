# The `wurster` launcher.
add_library(wurster_launcher STATIC src/launcher.cpp src/sweep.cpp)
target_include_directories(wurster_launcher PUBLIC include)
target_link_libraries(wurster_launcher PRIVATE wurster_runconfig wurster_config wurster_io
  wurster_checkpoint wurster_transport wurster_warnings)

add_executable(wurster src/main.cpp)
target_link_libraries(wurster PRIVATE wurster_launcher wurster_warnings)
