// From tracks to 3D points (reference paper, II.E, and beyond it): every observation of a track
// kept with the pose it was seen from, its rays, the epipolar check against the telemetry's motion,
// triangulation once the rays have parallax enough, and the update of the feature map. One class,
// so the simulator, replay and Python users run the same bookkeeping.
// The declarations are in sightline/geometry/localization.hpp; this header includes it.
#pragma once

#include "sightline/geometry/localization.hpp"
