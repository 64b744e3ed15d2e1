// The Harris corner response (reference paper, eqs. 1-2) on any backend, bit-exact across backends.
// The declarations are in sightline/vision/harris.hpp; this header includes it.
#pragma once

#include "sightline/vision/harris.hpp"
