// The CSG module's whole interface: the tree (csg/tree.hpp), the builders
// of its accelerators (union_bvh.hpp, surface_bvh.hpp, light_buffers.hpp)
// and its evaluator along rays (evaluator.hpp).
#pragma once

#include "csg/evaluator.hpp"
#include "csg/light_buffers.hpp"
#include "csg/surface_bvh.hpp"
#include "csg/tree.hpp"
#include "csg/union_bvh.hpp"
