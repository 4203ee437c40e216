find_package(GTest REQUIRED)
include(GoogleTest)

# tests/testing/: the fixtures the test folders share (hand-made scenes, a prior source filled by
# the test, the files of tests/data/). It links the core only, so the core's own tests may use it.
file(GLOB HL_TESTING_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/testing/*.cc)
add_library(hl_testing STATIC ${HL_TESTING_SRCS})
target_include_directories(hl_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hl_testing PUBLIC hl_priors GTest::gtest)
target_compile_definitions(hl_testing PRIVATE HL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

# One test binary per source folder: tests/<dir>/*_test.cc -> hl_<name>_test linked with DEPS.
function(hl_add_test name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cc
                                   ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_helpers.cc)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
      HL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      HL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
      HL_BINARY="$<TARGET_FILE:hyperlayout>")
  # Labelled by binary, so a stage can run some suites: ctest -L 'hl_(coordinator|worker)_test'.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600 LABELS ${name})
endfunction()

hl_add_test(hl_base_test core/base hl_base)
hl_add_test(hl_geometry_test core/geometry hl_geometry)
hl_add_test(hl_scene_test core/scene hl_scene hl_testing)
hl_add_test(hl_formats_test core/formats hl_formats hl_testing)
hl_add_test(hl_corpus_test core/corpus hl_corpus hl_formats hl_testing)
hl_add_test(hl_priors_test core/priors hl_priors hl_formats hl_corpus hl_testing)
hl_add_test(hl_layout_test core/layout hl_layout hl_eval hl_corpus hl_testing)
# The engine with a prior store, files and the pipeline: golden set, corpus acceptance, batches.
hl_add_test(hl_pipeline_test pipeline hl_pipeline hl_layout hl_eval hl_formats hl_corpus hl_store
            hl_testing)
hl_add_test(hl_eval_test core/eval hl_eval hl_formats hl_testing)
hl_add_test(hl_render_test core/render hl_render hl_testing)
hl_add_test(hl_store_test store hl_store hl_formats hl_corpus hl_testing)
hl_add_test(hl_coordinator_test coordinator hl_coordinator hl_worker hl_testing)
hl_add_test(hl_worker_test worker hl_worker hl_coordinator hl_testing)
hl_add_test(hl_cli_test cli hl_process hl_formats hl_store hl_corpus hl_testing)
if(TARGET hl_cli_test)
  add_dependencies(hl_cli_test hyperlayout)  # the tests run the binary (HL_BINARY)
endif()
hl_add_test(hl_cluster_test cluster hl_process hl_testing hl_coordinator hl_worker hl_formats hl_corpus hl_store hl_priors)
# Jobs of 20,000 rooms through a loopback cluster (not run under the sanitizers: their size is
# the point, and the cluster tests cover the same code there).
hl_add_test(hl_scale_test scale hl_process hl_testing hl_coordinator hl_worker hl_formats hl_corpus hl_store hl_priors)
if(TARGET hl_scale_test)
  target_sources(hl_scale_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cluster/cluster_helpers.cc)
endif()
hl_add_test(hl_rpc_test rpc hl_rpc hl_store hl_testing)
# The security suite runs the cluster's processes too (their helpers are the cluster suite's).
hl_add_test(hl_security_test security hl_process hl_testing hl_rpc hl_coordinator hl_formats hl_corpus hl_store hl_priors)
target_sources(hl_security_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cluster/cluster_helpers.cc)
target_sources(hl_cli_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cluster/cluster_helpers.cc)
# Faults injected into real processes (a full disk needs root to mount its tmpfs).
hl_add_test(hl_chaos_test chaos hl_process hl_testing hl_coordinator hl_formats hl_corpus hl_store hl_priors)
target_sources(hl_chaos_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cluster/cluster_helpers.cc)
foreach(t hl_cluster_test hl_scale_test hl_security_test hl_chaos_test)
  add_dependencies(${t} hyperlayout)
endforeach()

# A cluster over network namespaces (root and iproute2; it fails without them): one host goes
# mid-job without a FIN. Its names and addresses are private to the run, so it needs no RUN_SERIAL.
add_test(NAME netns_multi_host
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns/multi_host_test.sh $<TARGET_FILE:hyperlayout>)
set_tests_properties(netns_multi_host PROPERTIES TIMEOUT 300 LABELS netns)

# The report page in headless Chromium (Debian's chromium; it fails without it): no console error,
# no request outside the report, a 3D view that draws (tests/report/).
add_test(NAME report_page_in_chromium
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/report_page_test.sh $<TARGET_FILE:hyperlayout>)
set_tests_properties(report_page_in_chromium PROPERTIES TIMEOUT 180 LABELS report)
add_test(NAME report_checker_self_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/check_report.py --self-test)
set_tests_properties(report_checker_self_test PROPERTIES TIMEOUT 120 LABELS report)

# Layout quality on a held-out set (issue 9): the project's frames furnished as a user would,
# laid out with imported reference-format priors and scored by `hyperlayout eval`.
add_test(NAME quality.furnished_frames
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/quality/furnished_frames_test.sh
                 $<TARGET_FILE:hyperlayout>)
set_tests_properties(quality.furnished_frames PROPERTIES TIMEOUT 120)

# deploy/: the manifests' structure, and every hyperlayout command line of the manifests, the
# compose file and the systemd units parsed by the binary (HYPERLAYOUT_PARSE_ONLY=1). Debian's
# python3, which has python3-yaml, whatever python3 comes first on PATH.
set(HL_DEPLOY_CHECK /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy/check_deploy.py)
add_test(NAME deploy.manifests COMMAND ${HL_DEPLOY_CHECK} manifests ${PROJECT_SOURCE_DIR})
add_test(NAME deploy.command_lines
         COMMAND ${HL_DEPLOY_CHECK} commands ${PROJECT_SOURCE_DIR} $<TARGET_FILE:hyperlayout>)
set_tests_properties(deploy.manifests deploy.command_lines PROPERTIES TIMEOUT 300)

add_subdirectory(fuzz)  # fuzz targets and their corpus replay tests (tests/fuzz/CMakeLists.txt)

# The core's own tests, and hl_testing that they share, link no store, RPC or application library
# (the stores are tested in hl_store_test, the engine with a store in hl_pipeline_test).
foreach(t hl_base_test hl_geometry_test hl_scene_test hl_formats_test hl_corpus_test hl_priors_test
          hl_layout_test hl_eval_test hl_render_test hl_testing)
  foreach(app hl_store hl_rpc hl_proto hl_coordinator hl_worker hl_codec hl_pipeline)
    hl_assert_no_link(${t} ${app})
  endforeach()
endforeach()
