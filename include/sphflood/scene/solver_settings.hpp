// Maps the scene's swe.*, walls.* and time.* keys onto the solver's configuration.
#pragma once

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/scene/scene.hpp"

namespace sphflood::scene {

// Solver settings of a 1-D or 2-D run from the resolved scene. Geometry (walls, domain box,
// bed) is set by the caller.
integrate::SimulationConfig simulation_config(const Scene& scene, int dim);

}  // namespace sphflood::scene
