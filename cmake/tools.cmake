# Command-line tools built on unik_core.
add_executable(unik_sim src/tools/unik_sim.cpp)
target_link_libraries(unik_sim unik_core)
target_compile_definitions(unik_sim PRIVATE UNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
unik_target_options(unik_sim)

find_package(benchmark REQUIRED)
add_executable(unik_bench src/tools/unik_bench.cpp)
target_link_libraries(unik_bench unik_core benchmark::benchmark)
unik_target_options(unik_bench)

# scripts/run unik_geo --utm 32N,500000,5000000[,YAW]: a UTM map origin as
# the LAT,LON,YAW that scripts/belief_geojson.py takes (and the reverse).
add_executable(unik_geo src/tools/unik_geo.cpp)
target_link_libraries(unik_geo unik_core)
unik_target_options(unik_geo)
