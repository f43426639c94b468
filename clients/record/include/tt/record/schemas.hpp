#pragma once
// The MCAP schema of each tt type: ONE self-contained OMG IDL text (DESIGN.md §6), so Foxglove and the
// mcap tools decode a recording without our idl/ folder. Built from the idl/*.idl files embedded at build time.

#include <functional>
#include <map>
#include <string>
#include <string_view>

namespace tt::record {

/// Text of `idl_file` with every `#include "X.idl"` replaced by the text of X (each file once, depth first,
/// so a type is defined before its use) and the include-guard lines (#ifndef, #define, #endif) removed: what
/// an IDL parser without a preprocessor (Foxglove's omgidl-parser) accepts. Throws std::invalid_argument for an
/// unknown file or include, an include cycle, or any other preprocessor directive.
[[nodiscard]] std::string resolve_idl(std::string_view idl_file,
                                      const std::map<std::string, std::string, std::less<>>& files);

/// resolve_idl over the IDL files of this build (idl/*.idl), e.g. self_contained_idl("RigState.idl").
[[nodiscard]] std::string self_contained_idl(std::string_view idl_file);

namespace detail {
/// File name -> verbatim text of idl/*.idl (generated source).
const std::map<std::string, std::string, std::less<>>& embedded_idl_files();
}  // namespace detail

}  // namespace tt::record
