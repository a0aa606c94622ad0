# Benchmarks (not tests): run by hand or by bench/run-benchmarks.sh.
add_executable(exchange_bench exchange_bench.cpp)
target_link_libraries(exchange_bench PRIVATE wurster_transport wurster_warnings)
add_executable(coupler_kernels_bench coupler_kernels_bench.cpp)
target_link_libraries(coupler_kernels_bench PRIVATE wurster_exchange wurster_warnings)
# Solids hold-up per region and tube mass flux per frame (bench/run-schemes.sh,
# bench/run-stiffness.sh): the analysis library's regions.
add_executable(region_holdup region_holdup.cpp)
target_link_libraries(region_holdup PRIVATE wurster_analysis wurster_warnings)
