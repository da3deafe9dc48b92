#pragma once
// A picture of one SAR episode at a time T as standalone SVG (the counterpart of Figure 2(a)
// of Liu et al. 2017): world bounds and grid, sites as rectangles labelled with their names
// (the muster distinct), walls, victims coloured by health class (delivered ones drawn in the
// muster with a blue ring and a tick), robots with their heading (UGVs as oriented arrows,
// the UAV as a quadrotor, each robot type in colours of its own), every victim they carry
// and their running macro-action, a time label and a legend that lists every robot type by
// name with its marker. Poses between control steps are interpolated (see frame_at).
//
// Markers are tagged for machines: every robot is one <g class="robot" data-robot="r">,
// every victim one <circle class="victim" data-victim="v" data-health-class="..."> (the
// legend uses neither attribute).
#include <string>
#include <vector>

#include "experiments/render/trace_reader.hpp"

namespace experiments::render {

// World (metres, y up) to picture (pixels, y down).
struct SvgLayout {
  double scale = 40;  // pixels per metre
  double left = 30, top = 56, right = 30, bottom = 96;
  int legend_type_rows = 1;  // rows of robot types in the legend (bottom has room for them)
  double world_x0 = 0, world_y1 = 0;
  double world_width_px = 0, world_height_px = 0;
  double width() const { return left + world_width_px + right; }
  double height() const { return top + world_height_px + bottom; }
  double x(double wx) const { return left + (wx - world_x0) * scale; }
  double y(double wy) const { return top + (world_y1 - wy) * scale; }
};

SvgLayout layout_for(const Trace& trace);

// The colours of a robot type's marker, one per entry of trace.robot_types (each type its own;
// the first ground and the first aerial type keep the UGV's and the UAV's).
struct RobotStyle {
  const char* fill;
  const char* stroke;
};
std::vector<RobotStyle> robot_type_styles(const Trace& trace);

// Fill colour of a victim of that class ("#rrggbb").
const char* health_class_colour(HealthClass c);

// The parts, each a sequence of SVG elements (no root tag).
std::string render_background(const Trace& trace, const SvgLayout& layout);  // world, grid, sites, walls
std::string render_legend(const Trace& trace, const SvgLayout& layout);
std::string render_frame(const Trace& trace, const Frame& frame, const SvgLayout& layout);  // victims, robots, labels

// The whole picture at time t (std::invalid_argument when t is outside the episode).
std::string render_svg(const Trace& trace, double t);

// Escapes &, <, >, " and ' for XML text and attributes.
std::string xml_escape(const std::string& s);

}  // namespace experiments::render
