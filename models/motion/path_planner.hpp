#pragma once
// Shortest collision-free path for a disc among axis-aligned wall rectangles inside world
// bounds, by a visibility graph: walls are inflated by the clearance (as squares, which is
// conservative: outside the inflated box the distance to the wall is >= clearance), the
// corners of the inflated boxes are the graph nodes, visibility between them is precomputed,
// and a query only links start and goal to the visible corners and runs Dijkstra. Paths are
// taut by construction (no grid, no string-pulling needed) and queries take microseconds.
// What it implements is defined in docs/sar-domain.md ("Robots and motion": with obstacles).
#include <optional>
#include <vector>

#include "models/motion/geometry.hpp"

namespace models::motion {

// Scratch for PathPlanner::plan, kept by a caller that plans often (the planner itself is
// shared and const). Not shared between threads.
struct PlanWorkspace {
  std::vector<double> to_start, to_goal, dist;
  std::vector<std::size_t> parent;
  std::vector<char> done;
  std::vector<Vec2> corners;
  std::vector<Vec2> frontier, next;  // snapping to free space
};

class PathPlanner {
 public:
  // `resolution` is the tolerance used to snap a start or goal that lies within the clearance
  // band (but not inside a wall) onto free space: the snap may move it by at most
  // clearance + resolution.
  PathPlanner(const Rect& world, std::vector<Rect> walls, double clearance, double resolution = 0.1);

  // Waypoints from `from` to `to` (both included), or nullopt when either point is outside the
  // world or inside a wall, or no collision-free path exists. If `from`/`to` lies within the
  // clearance band, the path first/last leg is the short straight move out of/into the band.
  std::optional<std::vector<Vec2>> plan(const Vec2& from, const Vec2& to) const;
  // Same, into `path` (false for nullopt, `path` then unspecified) with caller-owned scratch:
  // allocates nothing once the buffers have grown.
  bool plan(const Vec2& from, const Vec2& to, std::vector<Vec2>& path, PlanWorkspace& workspace) const;
  bool reachable(const Vec2& from, const Vec2& to) const;

  // True when the disc of radius `clearance` moved along [a, b] stays inside the world and
  // away from every wall (touching the clearance boundary counts as free).
  bool segment_free(const Vec2& a, const Vec2& b) const;
  // True when the disc centred at p is clear of walls and world bounds.
  bool point_free(const Vec2& p) const;

  const Rect& world() const { return world_; }
  const std::vector<Rect>& walls() const { return walls_; }
  double clearance() const { return clearance_; }

 private:
  std::optional<Vec2> snap_to_free(const Vec2& p, PlanWorkspace& ws) const;

  Rect world_;
  std::vector<Rect> walls_;
  std::vector<Rect> blocked_;  // walls inflated by the clearance
  Rect free_box_;              // world shrunk by the clearance
  double clearance_;
  double resolution_;
  std::vector<Vec2> nodes_;         // usable inflated corners
  std::vector<double> node_dist_;   // nodes_.size()^2 edge lengths, +inf when not visible
};

}  // namespace models::motion
