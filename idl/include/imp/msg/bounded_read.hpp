#pragma once
// The reader of a sequence<T, N> member of the contract (idl/bounded_strings.cmake puts it in
// place of fastddsgen's `dcdr >> m_x;`). Fast CDR's own reader refuses only a count larger
// than the bytes left, then sizes the vector from it: a 20 MB EpisodeRequest payload (the
// largest the contract allows) declaring 20 million candidates would construct 1.3 GB before
// failing. This one refuses a count over the bound first, then lets Fast CDR read as before.
#include <fastcdr/Cdr.h>
#include <fastcdr/exceptions/BadParamException.h>

#include <cstdint>
#include <vector>

namespace imp::msg {

template <class T>
void read_bounded(eprosima::fastcdr::Cdr& dcdr, std::vector<T>& v, std::uint32_t bound) {
  auto before = dcdr.getState();
  std::uint32_t count = 0;
  dcdr >> count;
  dcdr.setState(before);
  if (count > bound) {
    throw eprosima::fastcdr::exception::BadParamException("sequence longer than its bound");
  }
  dcdr >> v;
}

}  // namespace imp::msg
