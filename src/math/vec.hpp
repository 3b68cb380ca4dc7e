// The library's vector type is public (include/raycast/vec.hpp); this header
// keeps the math/ include path that internal code uses.
#pragma once

#include "raycast/vec.hpp"
