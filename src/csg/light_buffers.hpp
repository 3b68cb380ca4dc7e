// Light buffers (accel/light_buffer.hpp) over the root union's children,
// for shadow rays towards a light and for a pinhole camera's rays.
#pragma once

#include <optional>

#include "accel/light_buffer.hpp"
#include "math/vec.hpp"

namespace raycast {

struct CsgTree;

/// The light buffer of a point light at `light` over the root union's
/// bounded children (CsgTree::root_items), for CsgEvaluator::any_hit;
/// nullopt when the root union has too few for it to pay. `slack` is how
/// far from the light a shadow ray's line may pass (LightBuffer). With
/// Rays::kFrom, the same about a pinhole camera's eye, for its rays.
std::optional<LightBuffer> light_buffer_for(const CsgTree& tree, const Vec3& light, double slack,
                                            LightBuffer::Rays rays = LightBuffer::Rays::kToward);

}  // namespace raycast
