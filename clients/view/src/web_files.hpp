#pragma once
// The page tt-view serves: a fixed set of files read once at start-up (nothing else on disk is reachable).

#include <filesystem>
#include <map>
#include <string>

#include "socket_server.hpp"

namespace tt::view {

class WebFiles {
 public:
  /// Reads the page's files from `dir`; std::runtime_error naming a missing one.
  explicit WebFiles(const std::filesystem::path& dir);
  /// GET `path`: the file, or 404 (405 is not needed: websocketpp answers only GET).
  [[nodiscard]] HttpResponse get(const std::string& path) const;

 private:
  std::map<std::string, HttpResponse, std::less<>> files_;  // by URL path
};

}  // namespace tt::view
