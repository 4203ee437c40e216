cmake_minimum_required(VERSION 3.25)
project(hyperlayout VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
# Keep debug info small: two cores and many translation units.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(HL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HL_BUILD_BENCH "Build the benchmarks" ON)
option(HL_FUZZ "Fuzz targets with libFuzzer, ASan and UBSan (clang; scripts/fuzz.sh)" OFF)

find_package(Threads REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(Protobuf REQUIRED)          # module mode: Debian ships no Protobuf CMake config
find_package(gRPC CONFIG REQUIRED)
find_package(RocksDB CONFIG REQUIRED)
# The shared library: links faster than the 30 MB archive, and ThreadSanitizer's suppressions can
# name it (its internal synchronisation is invisible to an instrumented build).
if(TARGET RocksDB::rocksdb-shared)
  set(HL_ROCKSDB RocksDB::rocksdb-shared)
else()
  set(HL_ROCKSDB RocksDB::rocksdb)
endif()
find_package(spdlog CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(RapidJSON CONFIG REQUIRED)
find_package(Boost REQUIRED)             # header-only: Boost.Geometry inside hl_geometry
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
# Sanitizers (like box2d's option): HL_SANITIZE=address,undefined or HL_SANITIZE=thread builds every
# target with them; .ci/run runs the suite under both. Errors abort (no recovery) so a test fails.
set(HL_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined | thread | empty")
if(HL_SANITIZE)
  if(NOT HL_SANITIZE MATCHES "^(address,undefined|undefined,address|address|undefined|thread)$")
    message(FATAL_ERROR "HL_SANITIZE='${HL_SANITIZE}': use address,undefined or thread")
  endif()
  add_compile_options(-fsanitize=${HL_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${HL_SANITIZE})
  add_compile_definitions(HL_SANITIZE_BUILD=1)
  if(HL_SANITIZE MATCHES "thread")
    add_compile_definitions(HL_TSAN_BUILD=1)
  endif()
endif()

# gperftools' thread-caching allocator for the binary: protobuf messages are built on one thread
# and freed on another across the cluster's stages, which glibc's per-thread arenas serve poorly.
# Sanitizer builds keep the sanitizers' own allocator.
if(HL_SANITIZE)
  set(HL_TCMALLOC "")
else()
  find_library(HL_TCMALLOC NAMES tcmalloc_minimal REQUIRED)
endif()

# Strict warnings, errors by default (HL_WERROR=OFF turns them back into warnings; the sanitizer
# stages of CI use it, since GCC's -Wmaybe-uninitialized misfires inside libstdc++ under ASan).
# Exceptions, each deliberate:
#  -Wno-unused-parameter: interface overrides and gRPC callbacks name parameters they ignore.
#  -Wconversion only for the libraries (hl_add_library below), where a silent narrowing is a bug;
#   the CLI, tests and benchmarks turn counts into doubles for printing and ratios all the time.
option(HL_WERROR "Treat warnings as errors" ON)
add_compile_options(-Wall -Wextra -Wshadow -Wno-unused-parameter)
if(HL_WERROR)
  add_compile_options(-Werror)
endif()

# One folder is one target and one namespace. hl_add_library(NAME DIR DEPS...) globs DIR/*.cc.
function(hl_add_library name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cc
                                   ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/internal/*.cc)
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARGN})
    # clang's -Wconversion also means -Wsign-conversion; GCC's, the one the code passes, does not.
    target_compile_options(${name} PRIVATE -Wconversion
                           $<$<CXX_COMPILER_ID:Clang>:-Wno-sign-conversion>)
  else()  # header-only folder
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

# core/: the paper's algorithms. Standard library, Abseil, TBB (and RapidJSON in formats,
# Boost.Geometry in geometry's .cc files) only.
set(HL_ABSL absl::status absl::statusor absl::strings absl::str_format absl::flat_hash_map
            absl::flat_hash_set absl::span absl::synchronization absl::time absl::hash)
hl_add_library(hl_base core/base ${HL_ABSL})
hl_add_library(hl_geometry core/geometry hl_base)
# Private: no public header of core/ includes Boost (core/geometry/internal/ holds its adaptors).
target_link_libraries(hl_geometry PRIVATE Boost::headers)
# Boost 1.74 notes its own use of headers it deprecated on every include.
target_compile_definitions(hl_geometry PRIVATE BOOST_ALLOW_DEPRECATED_HEADERS)
hl_add_library(hl_scene core/scene hl_geometry)
hl_add_library(hl_formats core/formats hl_scene hl_priors)  # hl_priors: prior value types for the reference-prior import
# RapidJSON is header-only in /usr/include (its Debian config defines no target).
hl_add_library(hl_priors core/priors hl_scene TBB::tbb)
hl_add_library(hl_layout core/layout hl_priors)
hl_add_library(hl_eval core/eval hl_scene hl_layout hl_formats)
hl_add_library(hl_render core/render hl_scene)
hl_add_library(hl_corpus core/corpus hl_scene hl_formats)
set(HL_CORE_TARGETS hl_base hl_geometry hl_scene hl_formats hl_priors hl_layout hl_eval hl_render hl_corpus)
foreach(t ${HL_CORE_TARGETS})
  # Bit-identical layouts whatever the machine: no fused multiply-add contraction.
  get_target_property(kind ${t} TYPE)
  if(NOT kind STREQUAL "INTERFACE_LIBRARY")
    target_compile_options(${t} PRIVATE -ffp-contract=off)
  endif()
endforeach()

add_subdirectory(proto)
# process/: signals and the port announcement of the servers, child processes of this binary (for
# `bench` and the cluster tests).
hl_add_library(hl_process process hl_base)
find_package(OpenSSL REQUIRED)          # SHA-256 of bearer tokens (rpc/auth.cc)
hl_add_library(hl_rpc rpc hl_base hl_proto gRPC::grpc++ OpenSSL::Crypto
               spdlog::spdlog)
hl_add_library(hl_store store hl_priors hl_proto hl_rpc ${HL_ROCKSDB})
# pipeline/: file-to-file batch runs (SK files in, layouts, previews and stats out), shared by
# `layout` and the job client.
hl_add_library(hl_pipeline pipeline hl_layout hl_formats hl_render TBB::tbb)
# The dependency graph points one way (cli -> coordinator, worker -> store -> core): the
# coordinator and the worker are peers and neither links the other, directly or through another
# library. Checked at configure time, so a side edge fails the build.
function(hl_collect_links target out)
  set(seen ${${out}})
  get_target_property(libs ${target} LINK_LIBRARIES)
  if(NOT libs)
    return()
  endif()
  foreach(lib ${libs})
    if(TARGET ${lib} AND lib MATCHES "^hl_" AND NOT lib IN_LIST seen)
      list(APPEND seen ${lib})
      set(${out} ${seen})
      hl_collect_links(${lib} ${out})
      set(seen ${${out}})
    endif()
  endforeach()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()
function(hl_assert_no_link target forbidden)
  if(NOT TARGET ${target})
    return()
  endif()
  set(links "")
  hl_collect_links(${target} links)
  if(forbidden IN_LIST links)
    message(FATAL_ERROR "${target} links ${forbidden} (through: ${links}): a side edge in the "
                        "dependency graph")
  endif()
endfunction()
# codec/: conversions between the wire types and the core's, shared by coordinator and worker.
hl_add_library(hl_codec codec hl_layout hl_proto)
hl_add_library(hl_coordinator coordinator hl_codec hl_store hl_pipeline hl_layout hl_formats hl_proto spdlog::spdlog)
hl_add_library(hl_worker worker hl_codec hl_store hl_layout hl_proto TBB::tbb spdlog::spdlog)

# report/: the report page of every run. Three.js is Debian's libjs-three; report/assets.cc embeds
# it and the page's own script and styles into the binary (.incbin), so a report is complete
# wherever it is written and opens offline.
set(HL_THREE_DIR /usr/share/javascript/three)
set(HL_REPORT_ASSETS
    HL_ASSET_THREE=${HL_THREE_DIR}/build/three.min.js
    HL_ASSET_ORBIT=${HL_THREE_DIR}/examples/js/controls/OrbitControls.js
    HL_ASSET_THREE_COPYRIGHT=/usr/share/doc/libjs-three/copyright
    HL_ASSET_REPORT_JS=${PROJECT_SOURCE_DIR}/report/report.js
    HL_ASSET_REPORT_CSS=${PROJECT_SOURCE_DIR}/report/report.css)
hl_add_library(hl_report report hl_pipeline hl_layout hl_render)
set(asset_files "")
set(asset_hash "")
foreach(asset ${HL_REPORT_ASSETS})
  string(REGEX REPLACE "^([A-Z_]+)=(.*)$" "\\1;\\2" parts "${asset}")
  list(GET parts 0 name)
  list(GET parts 1 file)
  if(NOT EXISTS "${file}")
    message(FATAL_ERROR "${file} is missing: install the packages of scripts/install-deps.sh "
                        "(libjs-three)")
  endif()
  target_compile_definitions(hl_report PRIVATE ${name}="${file}")
  list(APPEND asset_files "${file}")
  file(SHA256 "${file}" sha)
  string(APPEND asset_hash "${sha}")
endforeach()
# The assembler reads the files, the compiler never sees them: their hash on the command line
# makes ccache tell versions apart, and a changed file re-runs CMake and recompiles assets.cc.
string(SHA256 asset_hash "${asset_hash}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${asset_files})
set_source_files_properties(report/assets.cc PROPERTIES
    OBJECT_DEPENDS "${asset_files}" COMPILE_DEFINITIONS HL_ASSETS_SHA256="${asset_hash}")

file(GLOB HL_CLI_SRCS CONFIGURE_DEPENDS cli/*.cc)
add_executable(hyperlayout ${HL_CLI_SRCS})
target_link_libraries(hyperlayout PRIVATE hl_process hl_rpc hl_coordinator hl_worker hl_store hl_report hl_pipeline hl_layout hl_eval
                      hl_render hl_corpus hl_formats CLI11::CLI11 spdlog::spdlog ${HL_TCMALLOC})

if(HL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HL_BUILD_BENCH)
  add_subdirectory(bench)
endif()

hl_assert_no_link(hl_coordinator hl_worker)
hl_assert_no_link(hl_worker hl_coordinator)
hl_assert_no_link(hl_store hl_coordinator)
hl_assert_no_link(hl_store hl_worker)
# The engine reads and writes no files: the SK readers and the renderers are the pipeline's.
hl_assert_no_link(hl_layout hl_formats)
hl_assert_no_link(hl_layout hl_render)
foreach(t ${HL_CORE_TARGETS})
  foreach(app hl_store hl_rpc hl_proto hl_coordinator hl_worker hl_codec hl_pipeline)
    hl_assert_no_link(${t} ${app})
  endforeach()
endforeach()
