// The renderer's Embree scene: small steps (terrain, box, cylinder) on the library's Embree owners
// (embree_scene.hpp: one device, its error sink, the scene), and the analytic cylinder that gives
// exact truth points.
#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "texture.hpp"

namespace sightline::sim::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

// A box face: a plane (outward normal, a corner) with the face's texture axes.
struct Face {
  Eigen::Vector3d normal, corner, tangent;  // tangent: the along-face axis of a wall
  bool wall = true;
  FaceTexture texture;
};

struct Scene::Body {
  Obstacle::Shape shape = Obstacle::Shape::Box;
  double north = 0, east = 0, radius = 0, base = 0;  // base: altitude of the bottom
  double top_down = 0, base_down = 0;                // NED down of the top and the bottom
  std::vector<Face> faces;                           // box: +x, -x, +y, -y (walls), top, bottom
  FaceTexture side, top;                             // cylinder
};

namespace {

FaceTexture texture_of(Texture kind, double scale, double albedo, std::uint32_t seed) {
  FaceTexture t;
  t.kind = kind;
  t.frequency = static_cast<float>(1.0 / scale);
  t.pitch = static_cast<float>(scale);
  t.albedo = static_cast<float>(albedo);
  t.seed = seed;
  return t;
}

// The nearest t in (t_near, t_far) where the ray meets the cylinder (side, top or bottom disc), or
// +infinity; `normal` receives the outward normal there.
double intersect_cylinder(const Scene::Body& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                          double t_near, double t_far, Eigen::Vector3d& normal) {
  const double ox = o.x() - c.north, oy = o.y() - c.east;
  double best = kInf;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 0) {
    const double b = ox * d.x() + oy * d.y(), cc = ox * ox + oy * oy - c.radius * c.radius;
    const double disc = b * b - a * cc;
    if (disc >= 0) {
      // Stable roots of a t^2 + 2 b t + cc = 0.
      const double q = -(b + std::copysign(std::sqrt(disc), b));
      double t1 = q / a, t2 = q != 0 ? cc / q : t1;
      if (t1 > t2) std::swap(t1, t2);
      for (double t : {t1, t2}) {
        const double z = o.z() + t * d.z();
        if (t > t_near && t < t_far && z >= c.top_down && z <= c.base_down) {
          best = t;
          normal = Eigen::Vector3d(ox + t * d.x(), oy + t * d.y(), 0) / c.radius;
          break;
        }
      }
    }
  }
  if (d.z() != 0) {
    for (const double plane : {c.top_down, c.base_down}) {
      const double t = (plane - o.z()) / d.z();
      const double x = ox + t * d.x(), y = oy + t * d.y();
      if (t > t_near && t < std::min(t_far, best) && x * x + y * y <= c.radius * c.radius) {
        best = t;
        normal = Eigen::Vector3d(0, 0, plane == c.top_down ? -1 : 1);
      }
    }
  }
  return best;
}

void cylinder_bounds(const RTCBoundsFunctionArguments* args) {
  const auto& c = *static_cast<const Scene::Body*>(args->geometryUserPtr);
  RTCBounds* b = args->bounds_o;
  b->lower_x = static_cast<float>(c.north - c.radius) - 1e-3f;
  b->upper_x = static_cast<float>(c.north + c.radius) + 1e-3f;
  b->lower_y = static_cast<float>(c.east - c.radius) - 1e-3f;
  b->upper_y = static_cast<float>(c.east + c.radius) + 1e-3f;
  b->lower_z = static_cast<float>(c.top_down) - 1e-3f;
  b->upper_z = static_cast<float>(c.base_down) + 1e-3f;
}

void cylinder_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto& c = *static_cast<const Scene::Body*>(args->geometryUserPtr);
  const unsigned n = args->N;
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, n);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, n);
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] == 0) continue;
    const Eigen::Vector3d o(RTCRayN_org_x(ray, n, i), RTCRayN_org_y(ray, n, i),
                            RTCRayN_org_z(ray, n, i));
    const Eigen::Vector3d d(RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i),
                            RTCRayN_dir_z(ray, n, i));
    Eigen::Vector3d normal;
    const double t =
        intersect_cylinder(c, o, d, RTCRayN_tnear(ray, n, i), RTCRayN_tfar(ray, n, i), normal);
    if (!(t < kInf)) continue;
    RTCRayN_tfar(ray, n, i) = static_cast<float>(t);
    RTCHitN_Ng_x(hit, n, i) = static_cast<float>(normal.x());
    RTCHitN_Ng_y(hit, n, i) = static_cast<float>(normal.y());
    RTCHitN_Ng_z(hit, n, i) = static_cast<float>(normal.z());
    RTCHitN_u(hit, n, i) = 0.0f;
    RTCHitN_v(hit, n, i) = 0.0f;
    RTCHitN_primID(hit, n, i) = args->primID;
    RTCHitN_geomID(hit, n, i) = args->geomID;
    RTCHitN_instID(hit, n, i, 0) = args->context->instID[0];
  }
}

}  // namespace

Scene::Scene(const Scenario& scenario) : device_("Renderer"), scene_(device_) {
  const Terrain terrain = make_terrain(scenario);
  add_terrain(scenario, terrain);
  for (std::size_t i = 0; i < scenario.obstacles.size(); ++i) {
    const Obstacle& o = scenario.obstacles[i];
    const double base = obstacle_base(o, terrain);
    if (o.shape == Obstacle::Shape::Box)
      add_box(scenario, i, base);
    else
      add_cylinder(scenario, i, base);
  }
  scene_.commit("building the scene");
}

Scene::~Scene() = default;

void Scene::add_terrain(const Scenario& scenario, const Terrain& terrain) {
  const std::span<const float> v = terrain.mesh_vertices();
  const std::span<const unsigned> t = terrain.mesh_indices();
  terrain_vertices_.assign(v.begin(), v.end());
  terrain_indices_.assign(t.begin(), t.end());
  scene_.attach(embree::triangle_mesh(device_, v, t), kTerrainGeometry);
  const TerrainSpec& s = scenario.terrain;
  terrain_texture_ = texture_of(s.texture, s.texture_scale, s.albedo, seed_of(scenario.seed, 0, 0));
}

void Scene::add_box(const Scenario& scenario, std::size_t index, double base) {
  const Obstacle& o = scenario.obstacles[index];
  auto body = std::make_unique<Body>();
  body->shape = o.shape;
  body->north = o.north, body->east = o.east, body->base = base;
  body->base_down = -base, body->top_down = -(base + o.height);
  // The box's axes in NED: x along yaw (clockwise from north), y to its right.
  const Eigen::Vector3d x(std::cos(o.yaw), std::sin(o.yaw), 0),
      y(-std::sin(o.yaw), std::cos(o.yaw), 0), down(0, 0, 1);
  const Eigen::Vector3d centre(o.north, o.east, 0);
  const double hx = o.size_north / 2, hy = o.size_east / 2;
  const Texture roof_kind = o.texture == Texture::Facade ? Texture::Noise : o.texture;
  std::vector<float> vertices;
  std::vector<unsigned> indices;
  const auto add_quad = [&](const Eigen::Vector3d(&q)[4], const Face& face) {
    const auto first = static_cast<unsigned>(vertices.size() / 3);
    for (const auto& p : q)
      vertices.insert(vertices.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                       static_cast<float>(p.z())});
    indices.insert(indices.end(), {first, first + 1, first + 2, first, first + 2, first + 3});
    body->faces.push_back(face);
  };
  const std::pair<Eigen::Vector3d, double> walls[4] = {{x, hx}, {-x, hx}, {y, hy}, {-y, hy}};
  for (int k = 0; k < 4; ++k) {
    const auto& [n, half] = walls[k];
    const Eigen::Vector3d side = n.cross(down);  // to the right, seen from outside
    const double half_side = k < 2 ? hy : hx;
    const Eigen::Vector3d mid = centre + half * n, left = mid - half_side * side,
                          right = mid + half_side * side;
    const Eigen::Vector3d lo(0, 0, body->base_down), hi(0, 0, body->top_down);
    Face f{n, left + lo, side, true,
           texture_of(o.texture, o.texture_scale, o.albedo, seed_of(scenario.seed, index + 1, k))};
    add_quad({left + lo, right + lo, right + hi, left + hi}, f);
  }
  for (int k = 0; k < 2; ++k) {
    const double z = k == 0 ? body->top_down : body->base_down;
    const Eigen::Vector3d c(o.north, o.east, z);
    Face f{
        Eigen::Vector3d(0, 0, k == 0 ? -1 : 1), c, x, false,
        texture_of(roof_kind, o.texture_scale, o.albedo, seed_of(scenario.seed, index + 1, 4 + k))};
    add_quad({c - hx * x - hy * y, c + hx * x - hy * y, c + hx * x + hy * y, c - hx * x + hy * y},
             f);
  }
  scene_.attach(embree::triangle_mesh(device_, vertices, indices),
                static_cast<unsigned>(index + 1));
  bodies_.push_back(std::move(body));
}

void Scene::add_cylinder(const Scenario& scenario, std::size_t index, double base) {
  const Obstacle& o = scenario.obstacles[index];
  if (!(o.radius > 0))
    throw Error("Renderer: obstacles[" + std::to_string(index) + "].radius must be positive");
  auto body = std::make_unique<Body>();
  body->shape = o.shape;
  body->north = o.north, body->east = o.east, body->radius = o.radius, body->base = base;
  body->base_down = -base, body->top_down = -(base + o.height);
  const Texture top_kind = o.texture == Texture::Facade ? Texture::Noise : o.texture;
  body->side =
      texture_of(o.texture, o.texture_scale, o.albedo, seed_of(scenario.seed, index + 1, 0));
  // A whole number of lattice cells around the circumference, so that the texture has no seam.
  const double circumference = 2 * std::numbers::pi * o.radius;
  const double cells = std::max(1.0, std::round(circumference / o.texture_scale));
  body->side.wrap = static_cast<std::int32_t>(cells);
  body->side.frequency = static_cast<float>(cells / circumference);
  body->top = texture_of(top_kind, o.texture_scale, o.albedo, seed_of(scenario.seed, index + 1, 1));
  RTCGeometry g = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, 1);
  rtcSetGeometryUserData(g, body.get());
  rtcSetGeometryBoundsFunction(g, cylinder_bounds, nullptr);
  rtcSetGeometryIntersectFunction(g, cylinder_intersect);
  scene_.attach(g, static_cast<unsigned>(index + 1));
  bodies_.push_back(std::move(body));
}

void Scene::describe(unsigned geom, unsigned prim, const Eigen::Vector3d& p, Surface& out) const {
  if (geom == kTerrainGeometry) {
    const unsigned* t = &terrain_indices_[3 * prim];
    const auto vertex = [&](unsigned k) {
      return Eigen::Vector3d(terrain_vertices_[3 * k], terrain_vertices_[3 * k + 1],
                             terrain_vertices_[3 * k + 2]);
    };
    const Eigen::Vector3d a = vertex(t[0]);
    Eigen::Vector3d n = (vertex(t[1]) - a).cross(vertex(t[2]) - a).normalized();
    out.normal = n.z() > 0 ? -n : n;  // the ground faces up
    out.u = p.x(), out.v = p.y();
    out.texture = &terrain_texture_;
    return;
  }
  const Body& b = *bodies_[geom - 1];
  if (b.shape == Obstacle::Shape::Box) {
    const Face& f = b.faces[prim / 2];
    out.normal = f.normal;
    out.u = f.wall ? (p - f.corner).dot(f.tangent) : p.x() - b.north;
    out.v = f.wall ? -p.z() - b.base : p.y() - b.east;
    out.texture = &f.texture;
    return;
  }
  const double dn = p.x() - b.north, de = p.y() - b.east, r = std::hypot(dn, de);
  const bool cap = std::abs(p.z() - b.top_down) < 1e-6 || std::abs(p.z() - b.base_down) < 1e-6 ||
                   r < b.radius * (1 - 1e-6);
  if (cap) {
    out.normal = Eigen::Vector3d(
        0, 0, std::abs(p.z() - b.top_down) < std::abs(p.z() - b.base_down) ? -1 : 1);
    out.u = dn, out.v = de;
    out.texture = &b.top;
    return;
  }
  out.normal = Eigen::Vector3d(dn / r, de / r, 0);
  double angle = std::atan2(de, dn);
  if (angle < 0) angle += 2 * std::numbers::pi;
  out.u = angle * b.radius, out.v = -p.z() - b.base;
  out.texture = &b.side;
}

double Scene::refine(unsigned geom, unsigned prim, const Ray& ray, double t) const {
  const auto plane = [&](const Eigen::Vector3d& n, const Eigen::Vector3d& q) {
    const double dn = ray.direction.dot(n);
    return dn != 0 ? (q - ray.origin).dot(n) / dn : t;
  };
  if (geom == kTerrainGeometry) {
    const unsigned* k = &terrain_indices_[3 * prim];
    const auto vertex = [&](unsigned i) {
      return Eigen::Vector3d(terrain_vertices_[3 * i], terrain_vertices_[3 * i + 1],
                             terrain_vertices_[3 * i + 2]);
    };
    const Eigen::Vector3d a = vertex(k[0]);
    return plane((vertex(k[1]) - a).cross(vertex(k[2]) - a), a);
  }
  const Body& b = *bodies_[geom - 1];
  if (b.shape == Obstacle::Shape::Box)
    return plane(b.faces[prim / 2].normal, b.faces[prim / 2].corner);
  // Around Embree's float distance, so that the same surface is found again in double.
  Eigen::Vector3d normal;
  const double slack = 1e-3 * (1 + t);
  const double exact =
      intersect_cylinder(b, ray.origin, ray.direction, std::max(0.0, t - slack), t + slack, normal);
  return exact < kInf ? exact : t;
}

}  // namespace sightline::sim::detail
