// The Damerau–Levenshtein distance against a brute force: a breadth-first
// search over every string reachable by single edits (insert, delete,
// substitute, swap two adjacent characters) finds the true distance.
#include "core/edit_distance.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <map>
#include <random>
#include <set>
#include <string>

namespace raycast {
namespace {

// The fewest single edits from a to b, searching strings over `alphabet`
// no longer than max(|a|, |b|) + 1 (an optimal edit sequence never needs a
// longer intermediate string here).
int brute_force(const std::string& a, const std::string& b, const std::string& alphabet) {
  const size_t limit = std::max(a.size(), b.size()) + 1;
  std::map<std::string, int> seen{{a, 0}};
  std::deque<std::string> queue{a};
  while (!queue.empty()) {
    const std::string s = queue.front();
    queue.pop_front();
    const int d = seen[s];
    if (s == b) return d;
    std::vector<std::string> next;
    for (size_t i = 0; i <= s.size(); ++i) {
      if (s.size() < limit)
        for (char c : alphabet) next.push_back(s.substr(0, i) + c + s.substr(i));
      if (i < s.size()) {
        next.push_back(s.substr(0, i) + s.substr(i + 1));
        for (char c : alphabet)
          if (c != s[i]) next.push_back(s.substr(0, i) + c + s.substr(i + 1));
        if (i + 1 < s.size()) {
          std::string t = s;
          std::swap(t[i], t[i + 1]);
          next.push_back(t);
        }
      }
    }
    for (const std::string& t : next)
      if (seen.emplace(t, d + 1).second) queue.push_back(t);
  }
  return -1;
}

TEST(EditDistance, KnownPairs) {
  EXPECT_EQ(damerau_levenshtein("", ""), 0);
  EXPECT_EQ(damerau_levenshtein("abc", ""), 3);
  EXPECT_EQ(damerau_levenshtein("", "ab"), 2);
  EXPECT_EQ(damerau_levenshtein("--fvo", "--fov"), 1);  // one transposition
  EXPECT_EQ(damerau_levenshtein("--size", "--seed"), 3);
  EXPECT_EQ(damerau_levenshtein("kitten", "sitting"), 3);
  // The unrestricted distance: "ca" -> "ac" -> "abc" is 2 (the restricted
  // "optimal string alignment" distance says 3).
  EXPECT_EQ(damerau_levenshtein("ca", "abc"), 2);
}

TEST(EditDistance, MatchesBreadthFirstSearchOnRandomStrings) {
  std::mt19937 rng(28);
  const std::string alphabet = "abc";
  std::uniform_int_distribution<int> length(0, 4), letter(0, 2);
  auto random_string = [&] {
    std::string s;
    for (int n = length(rng); n > 0; --n) s += alphabet[static_cast<size_t>(letter(rng))];
    return s;
  };
  for (int trial = 0; trial < 300; ++trial) {
    const std::string a = random_string(), b = random_string();
    ASSERT_EQ(damerau_levenshtein(a, b), brute_force(a, b, alphabet)) << "'" << a << "' -> '" << b << "'";
    EXPECT_EQ(damerau_levenshtein(a, b), damerau_levenshtein(b, a));
  }
}

}  // namespace
}  // namespace raycast
