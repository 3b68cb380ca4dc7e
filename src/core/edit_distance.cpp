// Damerau–Levenshtein distance (edit_distance.hpp).
#include "core/edit_distance.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

namespace raycast {

int damerau_levenshtein(std::string_view a, std::string_view b) {
  // d(i, j) = distance between a[0, i) and b[0, j), stored shifted by one so
  // that row and column -1 hold the "infinite" border.
  const int n = static_cast<int>(a.size()), m = static_cast<int>(b.size());
  const int inf = n + m;
  const int w = m + 2;
  std::vector<int> d(static_cast<size_t>(n + 2) * static_cast<size_t>(w));
  auto at = [&](int i, int j) -> int& {
    return d[static_cast<size_t>(i + 1) * static_cast<size_t>(w) + static_cast<size_t>(j + 1)];
  };
  at(-1, -1) = inf;
  for (int i = 0; i <= n; ++i) at(i, -1) = inf, at(i, 0) = i;
  for (int j = 0; j <= m; ++j) at(-1, j) = inf, at(0, j) = j;
  std::array<int, 256> last_row{};  // the last row (1-based) where each byte was seen in a
  for (int i = 1; i <= n; ++i) {
    int last_col = 0;  // the last column in this row where a[i-1] matched
    for (int j = 1; j <= m; ++j) {
      const int i1 = last_row[static_cast<unsigned char>(b[static_cast<size_t>(j - 1)])];
      const int j1 = last_col;
      const int cost = a[static_cast<size_t>(i - 1)] == b[static_cast<size_t>(j - 1)] ? 0 : 1;
      if (cost == 0) last_col = j;
      at(i, j) = std::min({at(i - 1, j - 1) + cost, at(i, j - 1) + 1, at(i - 1, j) + 1,
                           at(i1 - 1, j1 - 1) + (i - i1 - 1) + 1 + (j - j1 - 1)});
    }
    last_row[static_cast<unsigned char>(a[static_cast<size_t>(i - 1)])] = i;
  }
  return at(n, m);
}

}  // namespace raycast
