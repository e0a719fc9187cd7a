#include "imp/viewer/static_files.hpp"

#include <sys/stat.h>

namespace imp::viewer {

namespace {

bool acceptable(const std::string& path) {
  if (path.empty() || path.size() > 512 || path[0] != '/') return false;
  for (char c : path) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-' || c == '/';
    if (!ok) return false;
  }
  // No segment may start with '.': this refuses "..", "." and hidden files alike.
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (path[i] == '/' && path[i + 1] == '.') return false;
  }
  return path.find("//") == std::string::npos;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

std::optional<std::string> resolve_static(const std::map<std::string, std::string>& roots,
                                          const std::string& url_path) {
  std::string path = url_path.substr(0, url_path.find_first_of("?#"));
  if (path == "/") path = "/index.html";
  if (!acceptable(path)) return std::nullopt;
  const std::pair<const std::string, std::string>* best = nullptr;
  for (const auto& root : roots) {
    if (path.compare(0, root.first.size(), root.first) == 0 &&
        (!best || root.first.size() > best->first.size())) {
      best = &root;
    }
  }
  if (!best) return std::nullopt;
  const std::string file = best->second + "/" + path.substr(best->first.size());
  struct stat st {};
  if (stat(file.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  return file;
}

std::string content_type(const std::string& path) {
  if (ends_with(path, ".html")) return "text/html; charset=utf-8";
  if (ends_with(path, ".js")) return "text/javascript; charset=utf-8";
  if (ends_with(path, ".css")) return "text/css; charset=utf-8";
  if (ends_with(path, ".json")) return "application/json";
  if (ends_with(path, ".png")) return "image/png";
  if (ends_with(path, ".svg")) return "image/svg+xml";
  return "application/octet-stream";
}

}  // namespace imp::viewer
