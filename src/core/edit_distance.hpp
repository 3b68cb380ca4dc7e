// The edit distance that suggestions for mistyped names are chosen by.
#pragma once

#include <string_view>

namespace raycast {

/// The Damerau–Levenshtein distance: the fewest insertions, deletions,
/// substitutions and transpositions of adjacent characters that turn `a`
/// into `b` (the unrestricted distance, by Lowrance and Wagner's algorithm,
/// "An Extension of the String-to-String Correction Problem", J. ACM 22(2),
/// 1975). Bytes are compared, not code points.
int damerau_levenshtein(std::string_view a, std::string_view b);

}  // namespace raycast
