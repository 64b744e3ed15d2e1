// Camera, gimbal and vehicle frames (docs/architecture.md, "Frames and units"), rays through
// pixels, and the localisation of a feature from its rays (reference paper, II.E, eqs. 7-12, and
// beyond it, N rays).
//
// Metres, radians. Inertial frame north-east-down (NED). Body attitude yaw psi, pitch theta, roll
// phi (Z-Y-X): R_body_to_ned = Rz(psi) Ry(theta) Rx(phi). Gimbal azimuth (about body z, positive to
// the right) then elevation (about the gimbal's y, positive up): R_gimbal_to_body = Rz(az) Ry(el).
// The gimbal frame has x along the optical axis, y right, z down; the camera frame has x right,
// y down, z along the optical axis (Beard & McLain, Small Unmanned Aircraft, ch. 2 and 13).
// The declarations are in sightline/geometry/frames.hpp and rays.hpp; this header includes both.
#pragma once

#include "sightline/geometry/frames.hpp"
#include "sightline/geometry/rays.hpp"
