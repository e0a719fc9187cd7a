#pragma once
// File names of a rotated recording: <stem>.jsonl (part 0, the active file), <stem>.<N>.jsonl.

#include <map>
#include <string>

namespace imp::logger::detail {

std::string part_name(const std::string& stem, unsigned index);
/// Splits a file name into stem and part index; false when it is not "<stem>[.<N>].jsonl".
bool parse_part_name(const std::string& file_name, std::string& stem, unsigned& index);
/// The existing parts of `stem` in `dir`, by index.
std::map<unsigned, std::string> list_parts(const std::string& dir, const std::string& stem);

}  // namespace imp::logger::detail
