// Feature selection (reference paper, II.C): the strongest corners of a Harris response, spread
// out.
// The declarations are in sightline/vision/selection.hpp; this header includes it.
#pragma once

#include "sightline/vision/selection.hpp"
