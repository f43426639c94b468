# tt::mcap: MCAP writer and reader (mcap.dev spec), no DDS. Chunk compression: zstd and lz4 (Debian's
# libzstd-dev, liblz4-dev, found through pkg-config: neither ships a CMake package on Debian 12).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TT_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(TT_LZ4 REQUIRED IMPORTED_TARGET liblz4)

add_library(tt_mcap
  src/codec.cpp
  src/reader.cpp
  src/writer.cpp)
add_library(tt::mcap ALIAS tt_mcap)
target_sources(tt_mcap PRIVATE include/tt/mcap/mcap.hpp src/codec.hpp)
target_include_directories(tt_mcap PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(tt_mcap PRIVATE PkgConfig::TT_ZSTD PkgConfig::TT_LZ4)
target_compile_features(tt_mcap PUBLIC cxx_std_20)
set_target_properties(tt_mcap PROPERTIES POSITION_INDEPENDENT_CODE ON)
tt_warnings(tt_mcap)

# The libFuzzer target of the reader (clients/mcap/fuzz), run for a bounded time by ctest (label slow). libFuzzer
# comes with clang (Debian: clang, libclang-rt-14-dev), so the target is built by a clang++ sub-build whatever
# compiler this build uses, and only when that clang++ really links -fsanitize=fuzzer; otherwise it is left out
# with a note, and nothing fails.
option(TT_MCAP_FUZZ "Build and run (ctest -L slow) the libFuzzer target of the MCAP reader when clang++ has it" ON)
set(TT_MCAP_FUZZ_SECONDS 30 CACHE STRING "How long the ctest entry mcap_reader_fuzz fuzzes")
if(TT_MCAP_FUZZ AND BUILD_TESTING)
  find_program(TT_FUZZ_CXX NAMES clang++ clang++-14 DOC "clang++ for the libFuzzer target of tt::mcap")
  if(TT_FUZZ_CXX AND NOT TT_FUZZ_CXX_CHECKED STREQUAL TT_FUZZ_CXX)
    set(probe_dir "${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe")
    file(MAKE_DIRECTORY "${probe_dir}")
    file(WRITE "${probe_dir}/probe.cpp"
         "#include <cstddef>\n#include <cstdint>\n"
         "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
    execute_process(COMMAND "${TT_FUZZ_CXX}" -std=c++20 -fsanitize=fuzzer,address,undefined probe.cpp -o probe
                    WORKING_DIRECTORY "${probe_dir}" RESULT_VARIABLE probe_result OUTPUT_QUIET ERROR_QUIET)
    if(probe_result EQUAL 0)
      set(works ON)
    else()
      set(works OFF)
    endif()
    set(TT_FUZZ_CXX_WORKS ${works} CACHE INTERNAL "TT_FUZZ_CXX links -fsanitize=fuzzer")
    set(TT_FUZZ_CXX_CHECKED "${TT_FUZZ_CXX}" CACHE INTERNAL "the compiler TT_FUZZ_CXX_WORKS is about")
  endif()
  if(TT_FUZZ_CXX AND TT_FUZZ_CXX_WORKS)
    include(ExternalProject)
    set(fuzz_bin "${CMAKE_CURRENT_BINARY_DIR}/fuzz-build")
    ExternalProject_Add(tt_mcap_reader_fuzz_build
      SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/fuzz"
      BINARY_DIR "${fuzz_bin}"
      CMAKE_ARGS -DCMAKE_CXX_COMPILER=${TT_FUZZ_CXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
                 -DTT_MCAP_DIR=${CMAKE_CURRENT_SOURCE_DIR}
      BUILD_ALWAYS ON  # the reader's sources are not the sub-build's own: let its make decide what changed
      INSTALL_COMMAND ""
      BUILD_BYPRODUCTS "${fuzz_bin}/tt_mcap_reader_fuzz")

    add_executable(tt_mcap_fuzz_seeds fuzz/make_seeds.cpp)
    target_link_libraries(tt_mcap_fuzz_seeds PRIVATE tt::mcap)
    tt_warnings(tt_mcap_fuzz_seeds)

    # Seeds: the generated small recordings and the checked-in test recordings (read up to -max_len). New
    # inputs go into fuzz-corpus, kept between runs so that each run starts where the last one stopped.
    set(fuzz_corpus "${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus")
    set(fuzz_seeds "${CMAKE_CURRENT_BINARY_DIR}/fuzz-seeds")
    file(MAKE_DIRECTORY "${fuzz_corpus}")
    add_test(NAME mcap_reader_fuzz_seeds COMMAND tt_mcap_fuzz_seeds "${fuzz_seeds}")
    set_tests_properties(mcap_reader_fuzz_seeds PROPERTIES LABELS slow FIXTURES_SETUP tt_mcap_fuzz_seeds)
    add_test(NAME mcap_reader_fuzz
             COMMAND "${fuzz_bin}/tt_mcap_reader_fuzz" -max_total_time=${TT_MCAP_FUZZ_SECONDS} -max_len=65536
                     -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "-artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/"
                     "${fuzz_corpus}" "${fuzz_seeds}" "${PROJECT_SOURCE_DIR}/tests/record/data")
    math(EXPR fuzz_timeout "${TT_MCAP_FUZZ_SECONDS} + 60")
    set_tests_properties(mcap_reader_fuzz PROPERTIES LABELS slow FIXTURES_REQUIRED tt_mcap_fuzz_seeds
                         TIMEOUT ${fuzz_timeout})
  else()
    message(STATUS "no clang++ with -fsanitize=fuzzer (Debian: clang libclang-rt-14-dev): "
                   "the MCAP reader's fuzz test is left out")
  endif()
endif()
