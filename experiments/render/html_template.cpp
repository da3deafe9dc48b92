// The HTML replay page: plain HTML, CSS and JavaScript, no external resources. Placeholders
// @@TITLE@@, @@SVG_SIZE@@, @@STATIC_SVG@@, @@TRACE_JSON@@, @@CONFIG_JSON@@ are filled by
// render_html (html_replay.cpp). The drawing rules mirror frame_at and render_frame.
#include "experiments/render/html_replay.hpp"

namespace experiments::render {

// One raw string literal on purpose (it is the page, not code): kept whole so that it can be read
// and edited as the HTML file it becomes.
const char* replay_template() {
  return R"HTMLPAGE(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>@@TITLE@@</title>
<style>
  body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 12px; background: #f0f0f0; color: #222; }
  h1 { font-size: 17px; margin: 0 0 8px 0; }
  #controls { display: flex; align-items: center; gap: 10px; margin-bottom: 8px; flex-wrap: wrap; }
  #controls button { font-size: 14px; min-width: 44px; padding: 3px 10px; }
  #scrub { width: 420px; }
  #time { font-weight: bold; font-size: 16px; min-width: 150px; font-variant-numeric: tabular-nums; }
  #stage { background: #f7f7f7; border: 1px solid #bbb; display: block; }
  #panel { display: flex; gap: 28px; margin-top: 8px; font-size: 13px; }
  #status { min-width: 260px; }
  #events { font-family: "DejaVu Sans Mono", monospace; font-size: 12px; white-space: pre; }
</style>
</head>
<body>
<h1 id="title">@@TITLE@@</h1>
<div id="controls">
  <button id="play" type="button" title="play / pause (space)">Play</button>
  <button id="back" type="button" title="one control step back (left arrow)">&#9664;</button>
  <button id="forward" type="button" title="one control step forward (right arrow)">&#9654;</button>
  <input id="scrub" type="range" min="0" max="1" step="0.01" value="0" aria-label="time">
  <span id="time">t = 0.00 s</span>
  <label>speed
    <select id="speed">
      <option value="0.25">0.25&times;</option>
      <option value="0.5">0.5&times;</option>
      <option value="1">1&times;</option>
      <option value="2">2&times;</option>
      <option value="4" selected>4&times;</option>
      <option value="8">8&times;</option>
      <option value="16">16&times;</option>
    </select>
  </label>
</div>
<svg id="stage" xmlns="http://www.w3.org/2000/svg" @@SVG_SIZE@@>
<rect x="0" y="0" width="100%" height="100%" fill="#f7f7f7"/>
@@STATIC_SVG@@
<g id="dynamic"></g>
</svg>
<div id="panel">
  <div id="status"></div>
  <div><b>recent events</b> (communication omitted)<div id="events"></div></div>
</div>
<script type="application/json" id="trace-data">@@TRACE_JSON@@</script>
<script type="application/json" id="render-config">@@CONFIG_JSON@@</script>
<script>
(function () {
  "use strict";
  var trace = JSON.parse(document.getElementById("trace-data").textContent);
  var cfg = JSON.parse(document.getElementById("render-config").textContent);
  var L = cfg.layout, NS = "http://www.w3.org/2000/svg";
  var steps = trace.steps, robots = trace.robots, victims = trace.victims, types = trace.robot_types;
  var tEnd = cfg.end_time, muster = trace.sites[0].rect;
  function X(x) { return L.left + (x - L.world_x0) * L.scale; }
  function Y(y) { return L.top + (L.world_y1 - y) * L.scale; }
  function wrap(a) { var p = Math.PI, q = (a + p) % (2 * p); if (q < 0) q += 2 * p; return q - p; }
  function el(name, attrs, parent) {
    var e = document.createElementNS(NS, name);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function healthClass(h) {
    if (h <= 0) return "deceased";
    if (h < cfg.critical_health) return "critical";
    if (h < cfg.high_health) return "medium";
    return "high";
  }
  function typeOf(r) {
    for (var i = 0; i < types.length; ++i) if (types[i].name === robots[r].type) return types[i];
    return null;
  }
  function maName(r, m) { return m < 0 ? "idle" : typeOf(r).macro_actions[m]; }
  function typeIndex(r) {
    for (var i = 0; i < types.length; ++i) if (types[i].name === robots[r].type) return i;
    return 0;
  }
  // Every victim a robot carries: the trace's list for a type that carries several, else the one.
  function load(rs) { return Array.isArray(rs.carrying) ? rs.carrying : rs.carrying >= 0 ? [rs.carrying] : []; }
  function loadText(l) { return l.map(function (v) { return "v" + v; }).join(", "); }

  // Where each victim was last carried, per step (for victims that died on board).
  var lastCarried = [], prev = victims.map(function () { return null; });
  steps.forEach(function (s) {
    s.robots.forEach(function (rs) { load(rs).forEach(function (v) { prev[v] = [rs.x, rs.y]; }); });
    lastCarried.push(prev.slice());
  });
  var slot = 0.5, cols = Math.max(1, Math.floor((muster[1] - muster[0] - 0.1) / slot));

  function stepIndex(t) {
    var lo = 0, hi = steps.length - 1;
    if (t < steps[0].t) return 0;
    while (lo < hi) { var mid = (lo + hi + 1) >> 1; if (steps[mid].t <= t) lo = mid; else hi = mid - 1; }
    return lo;
  }
  function frame(t) {
    var i = stepIndex(t), a = steps[i], b = i + 1 < steps.length ? steps[i + 1] : null;
    var al = b && b.t > a.t ? Math.min(1, Math.max(0, (t - a.t) / (b.t - a.t))) : 0;
    var rs = a.robots.map(function (p, r) {
      var q = b ? b.robots[r] : p;
      return { x: p.x + al * (q.x - p.x), y: p.y + al * (q.y - p.y), h: wrap(p.heading + al * wrap(q.heading - p.heading)),
               load: load(p), ma: p.macro_action };
    });
    var vs = victims.map(function (info, v) {
      var st = a.victims[v], f = { status: st, x: info.position[0], y: info.position[1], carrier: -1 };
      if (st === "delivered") {
        f.health = 1; f.cls = "delivered";
        f.x = muster[0] + slot * (0.5 + v % cols) + 0.05; f.y = muster[2] + slot * (0.5 + Math.floor(v / cols));
        return f;
      }
      f.health = st === "dead" ? 0 : Math.max(0, info.initial_health - info.decay_rate * t);
      if (t >= info.death_time) f.health = 0;
      if (f.health <= 0) f.status = "dead";
      f.cls = healthClass(f.health);
      for (var r = 0; r < rs.length; ++r) {
        var k = rs[r].load.indexOf(v);
        // Side by side across the robot when it carries several (0.3 m apart), as the SVG.
        if (k >= 0) { f.carrier = r; f.x = rs[r].x + 0.3 * (k - 0.5 * (rs[r].load.length - 1)); f.y = rs[r].y; }
      }
      if (f.carrier < 0 && lastCarried[i][v]) { f.x = lastCarried[i][v][0]; f.y = lastCarried[i][v][1]; }
      return f;
    });
    return { t: t, step: i, robots: rs, victims: vs };
  }

  // Markers, made once and updated per frame.
  var dyn = document.getElementById("dynamic");
  var gVictims = el("g", {}, dyn), gRobots = el("g", {}, dyn), gCarried = el("g", {}, dyn), gLabels = el("g", {}, dyn);
  var vr = Math.max(4, 0.2 * L.scale);
  var vMarks = victims.map(function (info, v) {
    var g = el("g", { "class": "victim-marker", "data-victim": v }, gVictims);
    var c = el("circle", { r: vr, "stroke-width": 1.2 }, g);
    var tick = el("path", { d: "M" + (-0.5 * vr) + ",0 L" + (-0.1 * vr) + "," + (0.45 * vr) + " L" + (0.55 * vr) + "," + (-0.45 * vr),
                            fill: "none", stroke: "white", "stroke-width": 2, "stroke-linecap": "round" }, g);
    var d = 0.5 * vr;
    var cross = el("path", { d: "M" + -d + "," + -d + " L" + d + "," + d + " M" + -d + "," + d + " L" + d + "," + -d,
                             stroke: "#bbbbbb", "stroke-width": 1.3 }, g);
    var label = el("text", { "font-size": Math.max(8, 0.22 * L.scale), fill: "#333" }, g);
    label.textContent = "v" + v;
    var title = el("title", {}, g);
    return { g: g, c: c, tick: tick, cross: cross, label: label, title: title };
  });
  function ugv(g, r, c) {
    el("polygon", { points: [-r, -0.8 * r, 0.55 * r, -0.8 * r, 1.45 * r, 0, 0.55 * r, 0.8 * r, -r, 0.8 * r].join(" "),
                    fill: c.fill, stroke: c.stroke, "stroke-width": 1.5, "stroke-linejoin": "round" }, g);
  }
  function uav(g, r, c) {
    var a = 0.75 * r, arms = el("g", { fill: c.fill, "fill-opacity": 0.35, stroke: c.stroke, "stroke-width": 1.2 }, g);
    [[-a, -a], [-a, a], [a, -a], [a, a]].forEach(function (p) {
      el("line", { x1: 0, y1: 0, x2: p[0], y2: p[1] }, arms);
      el("circle", { cx: p[0], cy: p[1], r: 0.45 * r }, arms);
    });
    el("circle", { cx: 0, cy: 0, r: 0.38 * r, fill: c.fill, stroke: c.stroke, "stroke-width": 1.2 }, g);
    el("line", { x1: 0, y1: 0, x2: 1.5 * r, y2: 0, stroke: c.stroke, "stroke-width": 2, "stroke-linecap": "round" }, g);
  }
  var rMarks = robots.map(function (info, r) {
    var rp = Math.max(6, info.radius * L.scale);
    var g = el("g", { "class": "robot-marker", "data-robot": r }, gRobots), inner = el("g", {}, g);
    var style = cfg.type_styles[typeIndex(r)];
    if (info.ground) ugv(inner, rp, style); else uav(inner, rp, style);
    var size = Math.min(13, Math.max(8, 0.24 * L.scale));
    var label = el("text", { "font-size": size, "text-anchor": "middle", fill: "#111", stroke: "white", "stroke-width": 3,
                             "paint-order": "stroke" }, gLabels);
    var title = el("title", {}, g);
    return { g: g, inner: inner, label: label, title: title, rp: rp, size: size };
  });

  var statusBox = document.getElementById("status"), eventsBox = document.getElementById("events");
  var timeText = document.getElementById("time"), scrub = document.getElementById("scrub");
  function fmt(x, d) { return Number(x).toFixed(d); }
  function describe(e) {
    var s = fmt(e.t, 2).padStart(7) + "  " + e.kind;
    if (e.robot !== undefined) s += " R" + e.robot;
    if (e.macro_action_name !== undefined) s += " " + e.macro_action_name;
    if (e.victim !== undefined) s += " v" + e.victim;
    if (e.site !== undefined) s += " " + trace.sites[e.site].name;
    if (e.reason !== undefined) s += " (" + e.reason + ")";
    return s;
  }
  var shown = trace.events.filter(function (e) { return e.kind !== "communication"; });

  function draw(t) {
    var f = frame(t);
    f.victims.forEach(function (v, i) {
      var m = vMarks[i], carried = v.carrier >= 0, r = carried ? 0.6 * vr : vr;
      (carried ? gCarried : gVictims).appendChild(m.g);
      m.g.setAttribute("transform", "translate(" + X(v.x) + " " + Y(v.y) + ")");
      m.g.setAttribute("data-health-class", v.cls);
      m.c.setAttribute("r", r);
      m.c.setAttribute("fill", cfg.colours[v.cls]);
      m.c.setAttribute("stroke", v.cls === "delivered" ? "#1f5fbf" : v.cls === "deceased" ? "#999999" : "#333333");
      m.c.setAttribute("stroke-width", v.cls === "delivered" ? 2.5 : 1.2);
      m.tick.setAttribute("display", v.cls === "delivered" ? "inline" : "none");
      m.cross.setAttribute("display", v.cls === "deceased" ? "inline" : "none");
      m.label.setAttribute("display", carried ? "none" : "inline");
      m.label.setAttribute("x", r + 1); m.label.setAttribute("y", -r + 1);
      m.title.textContent = "v" + i + ": " + v.status + ", health " + fmt(v.health, 2) + " (" + v.cls + ")";
    });
    f.robots.forEach(function (s, r) {
      var m = rMarks[r], x = X(s.x), y = Y(s.y);
      m.g.setAttribute("transform", "translate(" + x + " " + y + ")");
      m.inner.setAttribute("transform", "rotate(" + (-s.h * 180 / Math.PI) + ")");
      var label = "R" + r + " " + maName(r, s.ma) + (s.load.length ? " [" + loadText(s.load) + "]" : "");
      m.g.setAttribute("data-carried", s.load.length);
      m.label.textContent = label;
      m.label.setAttribute("x", x); m.label.setAttribute("y", y + m.rp + m.size + 1);
      m.title.textContent = "R" + r + " (" + robots[r].type + "): " + label;
    });
    timeText.textContent = "t = " + fmt(t, 2) + " s / " + fmt(tEnd, 1) + " s";
    scrub.value = t;
    var n = { waiting: 0, carried: 0, delivered: 0, dead: 0 };
    f.victims.forEach(function (v) { n[v.status] += 1; });
    statusBox.innerHTML = "";
    var lines = ["victims: saved " + n.delivered + ", lost " + n.dead + ", waiting " + n.waiting + ", carried " + n.carried,
                 "control step " + f.step + " of " + (steps.length - 1) + " (t = " + fmt(steps[f.step].t, 2) + " s); poses interpolated",
                 "episode: saved " + trace.summary.saved + ", lost " + trace.summary.lost + ", discounted return " +
                   fmt(trace.summary.discounted_return, 3) + ", length " + fmt(trace.summary.length, 1) + " s"];
    lines.forEach(function (s) { var d = document.createElement("div"); d.textContent = s; statusBox.appendChild(d); });
    var lo = 0, hi = shown.length;
    while (lo < hi) { var mid = (lo + hi) >> 1; if (shown[mid].t <= t) lo = mid + 1; else hi = mid; }
    eventsBox.textContent = shown.slice(Math.max(0, lo - 10), lo).map(describe).join("\n");
  }

  // Playback.
  var now = 0, playing = false, last = null;
  var playButton = document.getElementById("play"), speed = document.getElementById("speed");
  scrub.max = tEnd;
  function setTime(t) { now = Math.min(tEnd, Math.max(0, t)); draw(now); }
  function setPlaying(p) {
    playing = p; last = null;
    playButton.textContent = p ? "Pause" : "Play";
    if (p) { if (now >= tEnd) setTime(0); requestAnimationFrame(tickFrame); }
  }
  function tickFrame(ts) {
    if (!playing) return;
    if (last !== null) {
      setTime(now + (ts - last) / 1000 * Number(speed.value));
      if (now >= tEnd) { setPlaying(false); return; }
    }
    last = ts;
    requestAnimationFrame(tickFrame);
  }
  function stepBy(k) {
    setPlaying(false);
    var i = stepIndex(now);
    if (k < 0 && steps[i].t < now - 1e-9) k = 0;
    setTime(steps[Math.min(steps.length - 1, Math.max(0, i + k))].t);
  }
  playButton.addEventListener("click", function () { setPlaying(!playing); });
  document.getElementById("back").addEventListener("click", function () { stepBy(-1); });
  document.getElementById("forward").addEventListener("click", function () { stepBy(1); });
  scrub.addEventListener("input", function () { setPlaying(false); setTime(Number(scrub.value)); });
  document.addEventListener("keydown", function (e) {
    if (e.target && e.target.tagName === "SELECT") return;
    if (e.key === " ") { e.preventDefault(); setPlaying(!playing); }
    else if (e.key === "ArrowLeft") { e.preventDefault(); stepBy(-1); }
    else if (e.key === "ArrowRight") { e.preventDefault(); stepBy(1); }
  });
  var m = /t=([0-9.]+)/.exec(window.location.hash);
  setTime(m ? Number(m[1]) : 0);
  if (/play/.test(window.location.hash)) setPlaying(true);
})();
</script>
</body>
</html>
)HTMLPAGE";
}

}  // namespace experiments::render
