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
