#include "sightline/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "guidance/guidance_common.hpp"

namespace sightline {

using guidance_detail::finite_state;
using guidance_detail::kPi;
using guidance_detail::require;

OrbitController::OrbitController(OrbitParams p) : params_(p) {
  require(p.k > 0 && std::isfinite(p.k), "OrbitController: k must be positive");
  require(p.kappa > 0 && std::isfinite(p.kappa), "OrbitController: kappa must be positive");
  require(p.epsilon > 0 && std::isfinite(p.epsilon), "OrbitController: epsilon must be positive");
  require(p.alpha > 0 && std::isfinite(p.alpha), "OrbitController: alpha must be positive");
}

// The vector field (Beard & McLain's form; docs/architecture.md, "Guidance"): with gamma the angle
// from the centre to the vehicle and delta the distance,
//   chi_d = gamma + c (pi/2 + atan(k (delta - r)))
// points at the centre far away (chi_d -> gamma + c pi), is tangent on the circle (gamma + c pi/2:
// clockwise seen from above for c = +1), and points outward inside it (-> gamma at the centre).
double OrbitController::desired_course(const Eigen::Vector2d& p, const Eigen::Vector2d& centre,
                                       double r, int c) const {
  const Eigen::Vector2d d = p - centre;
  const double gamma = std::atan2(d.y(), d.x());
  return wrap_angle(gamma + c * (kPi / 2 + std::atan(params_.k * (d.norm() - r))));
}

// The sliding-mode law (eq. 13, re-derived). Let chi_tilde = chi_d - chi. Differentiating the
// field,
//   chi_d' = gamma' + c k delta' / (1 + (k (delta - r))^2),
// with delta' = V_g cos(chi - gamma) and gamma' = (V_g / delta) sin(chi - gamma) (the printed
// eq. 13 has 1 + k (delta - r)^2 in the denominator: a slip). With the course model
// chi' = alpha (chi_c - chi), choosing
//   chi_c = chi + (1 / alpha) (chi_d' + kappa sat(chi_tilde / epsilon))
// gives chi_tilde' = -kappa sat(chi_tilde / epsilon): outside the band |chi_tilde| falls at the
// rate kappa (V = chi_tilde^2 / 2 has V' = -kappa |chi_tilde|), so it reaches the band eps in at
// most |chi_tilde(0)| / kappa seconds, and inside it decays exponentially. kappa is divided by
// alpha once (the printed eq. 13 divides twice). The vehicle's bank limit caps chi'; the law
// assumes the model, which is why orbits tighter than the minimum turn radius are raised to it by
// the manager.
double OrbitController::command(const VehicleState& s, const Eigen::Vector2d& centre, double r,
                                int c) const {
  require(finite_state(s) && std::isfinite(s.ground_speed),
          "OrbitController.command: the state has a NaN or infinite value");
  require(centre.allFinite(), "OrbitController.command: centre is not finite");
  require(r > 0 && std::isfinite(r),
          "OrbitController.command: radius must be positive, got " + std::to_string(r));
  require(c == 1 || c == -1, "OrbitController.command: direction must be +1 or -1");
  const Eigen::Vector2d d = Eigen::Vector2d(s.north, s.east) - centre;
  const double delta = std::max(d.norm(), 1e-6);
  const double gamma = std::atan2(d.y(), d.x());
  const double vg = s.ground_speed;
  const double delta_rate = vg * std::cos(s.course - gamma);
  const double gamma_rate = vg / delta * std::sin(s.course - gamma);
  const double u = params_.k * (delta - r);
  const double chi_d_rate = gamma_rate + c * params_.k * delta_rate / (1 + u * u);
  const double chi_tilde = wrap_angle(desired_course({s.north, s.east}, centre, r, c) - s.course);
  const double sat = std::clamp(chi_tilde / params_.epsilon, -1.0, 1.0);
  return wrap_angle(s.course + (chi_d_rate + params_.kappa * sat) / params_.alpha);
}

}  // namespace sightline
