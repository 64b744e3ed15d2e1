// The known ground under the obstacles (reference paper, III): an Embree scene of the terrain, for
// the floors of bounding cylinders and the simulator's rays. Thread-safe once built.
// The declarations are in sightline/mapping/terrain.hpp; this header includes it.
#pragma once

#include "sightline/mapping/terrain.hpp"
