#include "recording_names.hpp"

#include <cctype>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace imp::logger::detail {

namespace fs = std::filesystem;

std::string part_name(const std::string& stem, unsigned index, const std::string& ext) {
  return index == 0 ? stem + ext : stem + "." + std::to_string(index) + ext;
}

bool parse_part_name(const std::string& name, std::string& stem, unsigned& index,
                     const std::string& ext) {
  if (name.size() <= ext.size() || name.compare(name.size() - ext.size(), ext.size(), ext) != 0) {
    return false;
  }
  std::string base = name.substr(0, name.size() - ext.size());
  const auto dot = base.rfind('.');
  if (dot != std::string::npos && dot + 1 < base.size() && dot > 0) {
    const std::string digits = base.substr(dot + 1);
    bool all_digits = digits.size() <= 9;
    for (char c : digits) all_digits = all_digits && std::isdigit(static_cast<unsigned char>(c));
    if (all_digits) {
      stem = base.substr(0, dot);
      index = static_cast<unsigned>(std::stoul(digits));
      return index > 0;
    }
  }
  stem = base;
  index = 0;
  return true;
}

std::map<unsigned, std::string> list_parts(const std::string& dir, const std::string& stem,
                                           const std::string& ext) {
  std::map<unsigned, std::string> parts;
  std::error_code ec;
  for (fs::directory_iterator it(dir.empty() ? "." : dir, ec), end; !ec && it != end;
       it.increment(ec)) {
    std::string s;
    unsigned i = 0;
    if (parse_part_name(it->path().filename().string(), s, i, ext) && s == stem) {
      parts[i] = it->path().string();
    }
  }
  return parts;
}

void shift_parts(const std::string& dir, const std::string& stem, const std::string& ext,
                 unsigned keep) {
  std::error_code ec;
  // Also leftovers of a larger `keep`.
  for (const auto& [index, file] : list_parts(dir, stem, ext)) {
    if (index + 1 >= keep) fs::remove(file, ec);
  }
  auto part = [&](unsigned i) { return (fs::path(dir) / part_name(stem, i, ext)).string(); };
  for (unsigned i = keep - 1; i-- > 0;) {
    if (!fs::exists(part(i))) continue;
    fs::rename(part(i), part(i + 1), ec);
    if (ec) {
      throw std::runtime_error("recording file " + part(i) + ": cannot rotate it (" +
                               ec.message() + ")");
    }
  }
}

std::vector<std::string> recording_parts(const std::string& path, const std::string& ext) {
  const fs::path p(path);
  std::string stem;
  unsigned index = 0;
  if (!parse_part_name(p.filename().string(), stem, index, ext)) return {path};
  const auto parts = list_parts(p.parent_path().string(), stem, ext);
  std::vector<std::string> files;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) files.push_back(it->second);
  if (files.empty()) files.push_back(path);  // let the reader report it missing
  return files;
}

}  // namespace imp::logger::detail
