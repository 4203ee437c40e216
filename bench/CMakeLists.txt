find_package(benchmark CONFIG REQUIRED)
# One benchmark binary per bench/*_bench.cc.
file(GLOB HL_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(src ${HL_BENCHES})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(hl_${stem} ${src})
  target_include_directories(hl_${stem} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(hl_${stem} PRIVATE hl_coordinator hl_worker hl_store hl_pipeline hl_layout hl_eval
                        hl_corpus hl_formats benchmark::benchmark)
  # The reference-format data the benchmarks read: $HL_REFERENCE_DIR when set, else this folder.
  target_compile_definitions(hl_${stem} PRIVATE
      HL_DEFAULT_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/data/reference")
endforeach()
