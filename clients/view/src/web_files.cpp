#include "web_files.hpp"

#include <fstream>
#include <iterator>
#include <stdexcept>

namespace tt::view {

namespace {
struct File {
  const char* url;
  const char* name;
  const char* content_type;
};
constexpr File kFiles[] = {
    {"/", "index.html", "text/html; charset=utf-8"},
    {"/index.html", "index.html", "text/html; charset=utf-8"},
    {"/view.js", "view.js", "text/javascript; charset=utf-8"},
    {"/view.css", "view.css", "text/css; charset=utf-8"},
};
}  // namespace

WebFiles::WebFiles(const std::filesystem::path& dir) {
  for (const File& f : kFiles) {
    std::ifstream in{dir / f.name, std::ios::binary};
    if (!in) throw std::runtime_error("the page's file " + (dir / f.name).string() + " cannot be read (--web-dir)");
    files_[f.url] = {200, f.content_type, {std::istreambuf_iterator<char>{in}, std::istreambuf_iterator<char>{}}};
  }
}

HttpResponse WebFiles::get(const std::string& path) const {
  const auto it = files_.find(path);
  if (it == files_.end()) return {404, "text/plain; charset=utf-8", "tt-view: no page at " + path + "\n"};
  return it->second;
}

}  // namespace tt::view
