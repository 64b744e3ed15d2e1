// What the guidance tests share: the obstacles they fly around.
#pragma once

#include "sightline/mapping/cylinders.hpp"

namespace sightline::test {

// A 100 m tall tower standing on the ground at altitude 0.
inline Cylinder tower(double north, double east, double radius) {
  Cylinder c;
  c.centre = {north, east};
  c.radius = radius;
  c.top = -100;
  c.floor = 0.0;
  return c;
}

}  // namespace sightline::test
