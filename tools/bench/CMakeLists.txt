# Benchmarks (Google Benchmark): speed is measured here, never asserted in tests.
find_package(benchmark REQUIRED)
add_executable(render_bench render_bench.cc)
target_link_libraries(render_bench PRIVATE latentslam_synth benchmark::benchmark)
lslam_warnings(render_bench)
add_executable(view_cells_bench view_cells_bench.cc)
target_link_libraries(view_cells_bench PRIVATE latentslam_core benchmark::benchmark)
lslam_warnings(view_cells_bench)
