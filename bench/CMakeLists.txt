# Benchmarks (not tests): run by hand or by bench/run-benchmarks.sh.
add_executable(exchange_bench exchange_bench.cpp)
target_link_libraries(exchange_bench PRIVATE wurster_transport wurster_warnings)
add_executable(coupler_kernels_bench coupler_kernels_bench.cpp)
target_link_libraries(coupler_kernels_bench PRIVATE wurster_exchange wurster_warnings)
