# The `wurster` launcher.
add_library(wurster_launcher STATIC src/launcher.cpp src/role_commands.cpp src/run_setup.cpp
  src/slurm.cpp src/sweep.cpp src/study.cpp
  src/geometry_export.cpp)
target_include_directories(wurster_launcher PUBLIC include)
# wurster_cli: the command line (PUBLIC: commands.hpp is CLI11's). wurster_dem_node: the
# DEM time-step check that wurster check and wurster run make before anything starts
# (dem::check_time_step, the one dem-node applies). wurster_cfd_backends (header-only): the
# gas backends' threads keys, which wurster slurm sets to the CPUs of a task.
target_link_libraries(wurster_launcher PUBLIC wurster_cli wurster_config PRIVATE wurster_runconfig
  wurster_io wurster_checkpoint wurster_transport wurster_dem_node wurster_geometry_config
  wurster_cfd_backends wurster_warnings yaml-cpp)
# wurster study finds the plotting module (python/wurster/study.py) of this source tree when
# it is not installed.
set_source_files_properties(src/study.cpp PROPERTIES COMPILE_DEFINITIONS
  WURSTER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(wurster src/main.cpp)
target_link_libraries(wurster PRIVATE wurster_launcher wurster_warnings)
