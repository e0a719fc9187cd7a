#pragma once
// Which file an HTTP GET path names: the viewer serves its page (services/viewer/web) and
// three.js (node_modules/three) from fixed directories, and nothing outside them. A path is
// accepted only if it is short, made of [A-Za-z0-9._/-], has no ".." segment and no
// hidden segment; the query string is ignored.

#include <map>
#include <optional>
#include <string>

namespace imp::viewer {

/// `roots`: URL prefix ("/", "/vendor/three/") -> directory. The longest matching prefix wins;
/// "/" alone names index.html. Returns the file's path when the path is acceptable and the
/// file is a regular file; nothing otherwise.
std::optional<std::string> resolve_static(const std::map<std::string, std::string>& roots,
                                          const std::string& url_path);

/// The Content-Type for a file name's extension (application/octet-stream when unknown).
std::string content_type(const std::string& path);

}  // namespace imp::viewer
