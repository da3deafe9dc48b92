#pragma once
// Planar geometry shared by the motion models: points, axis-aligned rectangles (walls, world
// bounds) and the few distance helpers the planners and ORCA need. Header-only and inline
// because these sit in the innermost control loops.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Core>

namespace models::motion {

using Vec2 = Eigen::Vector2d;

// 2-D cross product (z of a x b): > 0 when b is counter-clockwise of a.
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Angle wrapped to [-pi, pi).
inline double wrap_angle(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, two_pi);
  if (a < 0.0) a += two_pi;
  return a - std::numbers::pi;
}

// Axis-aligned rectangle [x0, x1] x [y0, y1] (closed).
struct Rect {
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;

  bool contains(const Vec2& p) const { return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1; }
  Vec2 center() const { return {0.5 * (x0 + x1), 0.5 * (y0 + y1)}; }
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  // Nearest point of the rectangle (p itself when inside).
  Vec2 closest_point(const Vec2& p) const { return {std::clamp(p.x(), x0, x1), std::clamp(p.y(), y0, y1)}; }
  // Euclidean distance from p to the rectangle; 0 inside.
  double squared_distance(const Vec2& p) const { return (p - closest_point(p)).squaredNorm(); }
  double distance(const Vec2& p) const { return std::sqrt(squared_distance(p)); }
  // Grown by `margin` on every side (shrunk when negative).
  Rect inflated(double margin) const { return {x0 - margin, x1 + margin, y0 - margin, y1 + margin}; }
  // Strictly inside (open rectangle): points on the boundary do not count.
  bool contains_strictly(const Vec2& p) const { return p.x() > x0 && p.x() < x1 && p.y() > y0 && p.y() < y1; }
  // True when segment [a, b] meets the open interior (slab clipping), so a segment that only
  // runs along an edge or touches a corner is not blocked.
  bool segment_crosses_interior(const Vec2& a, const Vec2& b) const;
  // Vertices in counter-clockwise order starting at (x0, y0).
  Vec2 vertex(int i) const {
    switch (i & 3) {
      case 0: return {x0, y0};
      case 1: return {x1, y0};
      case 2: return {x1, y1};
      default: return {x0, y1};
    }
  }
};

inline bool Rect::segment_crosses_interior(const Vec2& a, const Vec2& b) const {
  // Liang-Barsky on the open box: the parameter interval where a + t (b - a) is strictly
  // inside every slab; non-empty (with positive length or an interior point) means a crossing.
  double t_lo = 0.0, t_hi = 1.0;
  const Vec2 d = b - a;
  const double lo[2] = {x0, y0}, hi[2] = {x1, y1};
  for (int k = 0; k < 2; ++k) {
    const double ak = a[k], dk = d[k];
    if (dk == 0.0) {
      if (!(ak > lo[k] && ak < hi[k])) return false;
      continue;
    }
    double t1 = (lo[k] - ak) / dk, t2 = (hi[k] - ak) / dk;
    if (t1 > t2) std::swap(t1, t2);
    t_lo = std::max(t_lo, t1);
    t_hi = std::min(t_hi, t2);
    if (t_lo >= t_hi) return false;
  }
  return true;
}

// Distance from point p to segment [a, b].
inline double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

// Four slabs of the given thickness just outside `world`, so ORCA (which only knows walls)
// also keeps an agent inside the world.
inline std::vector<Rect> boundary_walls(const Rect& world, double thickness = 1.0) {
  return {{world.x0 - thickness, world.x1 + thickness, world.y0 - thickness, world.y0},
          {world.x0 - thickness, world.x1 + thickness, world.y1, world.y1 + thickness},
          {world.x0 - thickness, world.x0, world.y0, world.y1},
          {world.x1, world.x1 + thickness, world.y0, world.y1}};
}

}  // namespace models::motion
