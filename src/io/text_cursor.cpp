#include "io/text_cursor.hpp"

namespace raycast::text {

std::string quote(std::string_view s) {
  constexpr size_t kShown = 40;
  std::string out = "'";
  for (size_t i = 0; i < s.size() && i < kShown; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f)
      out += static_cast<char>(c);
    else
      out += fmt::format("\\x{:02x}", c);
  }
  if (s.size() > kShown) out += "...";
  return out + "'";
}

}  // namespace raycast::text
