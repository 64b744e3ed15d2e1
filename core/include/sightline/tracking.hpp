// Correlation tracking (reference paper, II.D): the score surfaces of eq. 3 on any backend, the
// peak and its sub-pixel position (eqs. 4-6) with the paper's checks, and a Tracker across frames.
// The declarations are in sightline/vision/track.hpp and sightline/vision/tracker.hpp; this header
// includes both.
#pragma once

#include "sightline/vision/track.hpp"
#include "sightline/vision/tracker.hpp"
