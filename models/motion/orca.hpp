#pragma once
// Optimal Reciprocal Collision Avoidance (van den Berg, Guy, Lin, Manocha 2011; the RVO2
// formulation). Each neighbour agent and each nearby wall edge gives a half-plane of allowed
// velocities; the new velocity is the one closest to the preferred velocity inside all of them
// and inside the max-speed disc (2-D LP, linear_program2). When they have no common point the
// 3-D LP (linear_program3) keeps the wall half-planes hard and minimises the largest violation
// of the agent half-planes.
//
// Synchronous use: compute every agent's new velocity from the old state, then move them all,
// so results do not depend on agent order (neighbours are also sorted by distance internally).
// What it implements is defined in docs/sar-domain.md ("Robots and motion": UGV motion).
#include <cstddef>
#include <span>
#include <vector>

#include "models/motion/geometry.hpp"

namespace models::motion {

struct OrcaNeighbor {
  Vec2 position;
  Vec2 velocity;
  double radius = 0.0;
};

struct OrcaParams {
  double neighbor_distance = 3.0;     // agents farther than this (centre to centre) are ignored
  double time_horizon = 2.0;          // s; agents are avoided for this long
  double obstacle_time_horizon = 1.0; // s; walls are avoided for this long
};

// Directed line; the allowed half-plane is on its left: cross(direction, point - v) <= 0.
struct OrcaLine {
  Vec2 point;
  Vec2 direction;  // unit
};

// Scratch buffers, kept by a caller that calls orca_velocity often, so the steady state does
// not allocate. Not shared between threads.
struct OrcaWorkspace {
  std::vector<OrcaLine> lines;
  std::vector<OrcaLine> projected;
  struct Edge {
    Vec2 a, b;          // wall edge from a to b, wall interior on its left
    Vec2 dir;           // unit direction from a to b
    Vec2 prev, next;    // unit directions of the previous and next edge of the same rectangle
    double dist_sq;
  };
  std::vector<Edge> edges;
  std::vector<std::pair<double, std::size_t>> agent_order;
};

// New velocity closest to `preferred` satisfying all ORCA constraints (|v| <= max_speed).
// `velocity` is the agent's current velocity; `time_step` is the period until the next
// velocity update (used to resolve an existing overlap within one step).
Vec2 orca_velocity(const Vec2& position, const Vec2& velocity, double radius, double max_speed, const Vec2& preferred,
                   std::span<const OrcaNeighbor> neighbors, std::span<const Rect> walls, const OrcaParams& params,
                   double time_step);

// Same, reusing `workspace` (no allocation once its buffers have grown).
Vec2 orca_velocity(const Vec2& position, const Vec2& velocity, double radius, double max_speed, const Vec2& preferred,
                   std::span<const OrcaNeighbor> neighbors, std::span<const Rect> walls, const OrcaParams& params,
                   double time_step, OrcaWorkspace& workspace);

// The ORCA half-planes alone (walls first, then agents); returns the number of wall lines.
std::size_t orca_lines(const Vec2& position, const Vec2& velocity, double radius, double max_speed,
                       std::span<const OrcaNeighbor> neighbors, std::span<const Rect> walls, const OrcaParams& params,
                       double time_step, OrcaWorkspace& workspace);

// 2-D LP: point in all half-planes and the disc |v| <= radius closest to `optimum` (or, with
// direction_opt, furthest along the unit vector `optimum`). Returns lines.size() on success,
// otherwise the index of the first line that could not be satisfied (`result` then holds the
// best point for the lines before it).
std::size_t linear_program2(std::span<const OrcaLine> lines, double radius, const Vec2& optimum, bool direction_opt,
                            Vec2& result);

// 3-D LP fallback: lines [0, num_hard) stay hard; from begin_line on, minimises the largest
// signed distance by which `result` violates the remaining lines. `scratch` is reused.
void linear_program3(std::span<const OrcaLine> lines, std::size_t num_hard, std::size_t begin_line, double radius,
                     Vec2& result, std::vector<OrcaLine>& scratch);

}  // namespace models::motion
