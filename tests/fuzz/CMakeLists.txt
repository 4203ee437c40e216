# Fuzz targets: tests/fuzz/<name>_fuzz.cc, each defining LLVMFuzzerTestOneInput.
# - Normal build: each links replay_main.cc and a ctest "fuzz_replay.<name>" replays
#   tests/fuzz/corpus/<name>/ (crash-free regression).
# - -DHL_FUZZ=ON with clang (scripts/fuzz.sh): libFuzzer + ASan + UBSan; the libraries are
#   instrumented with -fsanitize=fuzzer-no-link,address,undefined.
file(GLOB HL_FUZZ_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
set(HL_FUZZ_DEPS hl_coordinator hl_worker hl_store hl_layout hl_formats hl_proto)
# The JSON readers need hl_formats only (quicker to build); the others the cluster's libraries.
set(HL_FUZZ_JSON_TARGETS sk_scene_fuzz sk_room_fuzz front_house_fuzz model_info_fuzz catalog_fuzz
                         reference_priors_fuzz)

if(HL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HL_FUZZ=ON needs clang (CXX=clang++)")
  endif()
  # pointer-overflow stays recoverable so that tests/fuzz/ubsan.supp can silence RapidJSON's
  # (UBSAN_OPTIONS=halt_on_error=1 still stops at any other report).
  set(HL_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=all
                  -fsanitize-recover=pointer-overflow -fno-omit-frame-pointer)
  foreach(t hl_base hl_geometry hl_scene hl_formats hl_priors hl_layout hl_eval hl_render
            hl_corpus hl_proto hl_pipeline hl_codec hl_store hl_coordinator hl_worker)
    get_target_property(kind ${t} TYPE)
    if(NOT kind STREQUAL "INTERFACE_LIBRARY")
      target_compile_options(${t} PRIVATE -fsanitize=fuzzer-no-link ${HL_FUZZ_SAN})
    endif()
  endforeach()
  # The cluster targets need a few files of coordinator/, codec/ and store/: a library of just
  # those (built instrumented) instead of the whole gRPC service stack.
  add_library(hl_fuzz_codec STATIC ${PROJECT_SOURCE_DIR}/codec/codec.cc
                                   ${PROJECT_SOURCE_DIR}/store/record_convert.cc)
  target_include_directories(hl_fuzz_codec PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(hl_fuzz_codec PUBLIC hl_pipeline hl_layout hl_formats hl_proto)
  add_library(hl_fuzz_cluster STATIC
      ${PROJECT_SOURCE_DIR}/coordinator/room_intake.cc ${PROJECT_SOURCE_DIR}/coordinator/scheduler.cc
      ${PROJECT_SOURCE_DIR}/coordinator/encoded_room.cc ${PROJECT_SOURCE_DIR}/coordinator/job_table.cc
      ${PROJECT_SOURCE_DIR}/coordinator/task_queue.cc
      ${PROJECT_SOURCE_DIR}/coordinator/worker_registry.cc
      ${PROJECT_SOURCE_DIR}/coordinator/hyper_registry.cc
      ${PROJECT_SOURCE_DIR}/coordinator/journal.cc
      ${PROJECT_SOURCE_DIR}/coordinator/journal_families.cc
      ${PROJECT_SOURCE_DIR}/coordinator/crowding_stats.cc
      ${PROJECT_SOURCE_DIR}/coordinator/job_event_log.cc)
  target_include_directories(hl_fuzz_cluster PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(hl_fuzz_cluster PUBLIC hl_fuzz_codec ${HL_ROCKSDB} spdlog::spdlog)
  foreach(t hl_fuzz_codec hl_fuzz_cluster)
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer-no-link ${HL_FUZZ_SAN})
  endforeach()
  set(HL_FUZZ_DEPS hl_fuzz_cluster)
  set(HL_FUZZ_CODEC_TARGETS shard_task_fuzz store_record_fuzz)
else()
  add_library(hl_fuzz_replay_main STATIC replay_main.cc)
endif()

foreach(src ${HL_FUZZ_SRCS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  if(name IN_LIST HL_FUZZ_JSON_TARGETS)
    target_link_libraries(${name} PRIVATE hl_formats)
  elseif(name IN_LIST HL_FUZZ_CODEC_TARGETS)
    target_link_libraries(${name} PRIVATE hl_fuzz_codec)
  else()
    target_link_libraries(${name} PRIVATE ${HL_FUZZ_DEPS})
  endif()
  if(HL_FUZZ)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${HL_FUZZ_SAN})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer ${HL_FUZZ_SAN})
    add_test(NAME fuzz_replay.${name}
             COMMAND ${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_replay.${name} PROPERTIES ENVIRONMENT
        "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/ubsan.supp")
  else()
    target_link_libraries(${name} PRIVATE hl_fuzz_replay_main)
    add_test(NAME fuzz_replay.${name} COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  set_tests_properties(fuzz_replay.${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
endforeach()

# Writes the serialized-proto seeds of the corpora: hl_fuzz_seeds --write-seeds tests/fuzz/corpus
if(NOT HL_FUZZ)
  add_executable(hl_fuzz_seeds write_seeds.cc)
  target_include_directories(hl_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(hl_fuzz_seeds PRIVATE ${HL_FUZZ_DEPS} hl_corpus)
endif()
