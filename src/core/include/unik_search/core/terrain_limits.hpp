#pragma once
// Limits of the simulated world's terrain that every layer checks its
// parameters against (the renderer's height field, world_node's and
// sim_base_node's camera/terrain parameter).
namespace unik {

constexpr double kMaxTerrainAmplitudeM = 2.0;  // [m] the largest amplitude renderers accept

}  // namespace unik
