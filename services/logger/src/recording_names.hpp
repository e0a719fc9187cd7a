#pragma once
// File names of a rotated recording, for both formats: <stem><ext> (part 0, the active file),
// <stem>.<N><ext> for older parts (ext ".jsonl" or ".mcap").

#include <map>
#include <string>
#include <vector>

namespace imp::logger::detail {

std::string part_name(const std::string& stem, unsigned index, const std::string& ext);
/// Splits a file name into stem and part index; false when it is not "<stem>[.<N>]<ext>".
bool parse_part_name(const std::string& file_name, std::string& stem, unsigned& index,
                     const std::string& ext);
/// The existing parts of `stem` in `dir`, by index.
std::map<unsigned, std::string> list_parts(const std::string& dir, const std::string& stem,
                                           const std::string& ext);
/// Rotation: deletes the parts that would end up beyond `keep` files, then renames part i to
/// i + 1, oldest first. Throws std::runtime_error when a rename fails.
void shift_parts(const std::string& dir, const std::string& stem, const std::string& ext,
                 unsigned keep);
/// The parts of the recording that `path` belongs to, oldest first (just `path` when its name
/// is not a part name or no part exists).
std::vector<std::string> recording_parts(const std::string& path, const std::string& ext);

}  // namespace imp::logger::detail
