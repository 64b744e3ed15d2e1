// The sparse feature map, agglomerative clustering and bounding cylinders (reference paper, III).
// The declarations are in sightline/mapping/{clustering,cylinders,feature_map}.hpp; this header
// includes them.
#pragma once

#include "sightline/mapping/clustering.hpp"
#include "sightline/mapping/cylinders.hpp"
#include "sightline/mapping/feature_map.hpp"
