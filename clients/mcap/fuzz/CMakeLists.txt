# The libFuzzer build of tt::mcap's reader: a project of its own, built by clients/mcap/CMakeLists.txt through
# ExternalProject with clang++ (libFuzzer is clang's; the main build may well be g++). It compiles the reader's
# sources itself with AddressSanitizer and UBSan, so a fuzzed input that reads out of bounds or hits undefined
# behaviour aborts the run.
cmake_minimum_required(VERSION 3.22)
project(tt_mcap_fuzz LANGUAGES CXX)

set(TT_MCAP_DIR "${CMAKE_CURRENT_SOURCE_DIR}/.." CACHE PATH "clients/mcap")
find_package(PkgConfig REQUIRED)
pkg_check_modules(TT_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(TT_LZ4 REQUIRED IMPORTED_TARGET liblz4)

add_executable(tt_mcap_reader_fuzz
  reader_fuzz.cpp
  "${TT_MCAP_DIR}/src/codec.cpp"
  "${TT_MCAP_DIR}/src/reader.cpp")
target_include_directories(tt_mcap_reader_fuzz PRIVATE "${TT_MCAP_DIR}/include")
target_link_libraries(tt_mcap_reader_fuzz PRIVATE PkgConfig::TT_ZSTD PkgConfig::TT_LZ4)
target_compile_features(tt_mcap_reader_fuzz PRIVATE cxx_std_20)
set(tt_sanitizers -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_compile_options(tt_mcap_reader_fuzz PRIVATE ${tt_sanitizers} -fno-omit-frame-pointer
                       -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
target_link_options(tt_mcap_reader_fuzz PRIVATE ${tt_sanitizers})
