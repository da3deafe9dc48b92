#pragma once
// A self-contained HTML replay of a whole episode: the trace embedded as JSON
// (<script type="application/json" id="trace-data">), the static world (sites, walls, legend)
// as inline SVG drawn by svg_render, and plain JavaScript that draws robots and victims at
// any time with the same rules as frame_at (poses interpolated linearly between control
// steps, discrete state from the last step at or before t, health exact at t). Controls:
// play/pause, step back/forward, scrub slider, speed; `#t=12.5` in the URL opens at that
// time. No external resources.
#include <string>

#include "experiments/render/trace_reader.hpp"

namespace experiments::render {

std::string render_html(const Trace& trace);

// The page template (html_template.cpp) with @@NAME@@ placeholders.
const char* replay_template();

}  // namespace experiments::render
