# Benchmarks (Google Benchmark): speed is measured here, never asserted in tests.
find_package(benchmark REQUIRED)
add_executable(render_bench render_bench.cc)
target_link_libraries(render_bench PRIVATE latentslam_synth benchmark::benchmark)
lslam_warnings(render_bench)
