#include "anchoring/replay.hpp"

#include "anchoring/png_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <unordered_map>

#include <cairo.h>

#include "anchoring/scene_graph.hpp"
#include "pgm/errors.hpp"
#include "pgm/output_file.hpp"

namespace anchoring {
namespace {

// The page: style, canvas, controls and the drawing script. The frames are
// inserted between kPageHead and kPageTail as a JSON script element.
constexpr const char* kPageHead = R"HTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>anchoring replay</title>
<style>
body { font-family: sans-serif; margin: 12px; background: #fafafa; color: #222; font-size: 14px; }
h2 { margin: 0 0 6px 0; font-size: 18px; }
#controls, #toggles { margin: 6px 0; display: flex; gap: 10px; align-items: center; flex-wrap: wrap; }
#slider { width: 420px; }
#toggles label { cursor: pointer; }
.keys { color: #666; font-size: 12px; }
#main { display: flex; gap: 12px; align-items: flex-start; }
#stage { position: relative; }
#view { border: 1px solid #999; background: #fff; display: block; }
#tip { position: absolute; pointer-events: none; background: rgba(255,255,255,0.96); border: 1px solid #444;
       padding: 4px 6px; font-size: 12px; white-space: pre; box-shadow: 1px 1px 3px rgba(0,0,0,0.3); }
#side { width: 340px; }
#side h3 { font-size: 14px; margin: 10px 0 4px 0; }
#legend div { margin: 2px 0; font-size: 13px; }
.swatch { display: inline-block; width: 16px; height: 11px; margin-right: 6px; vertical-align: middle;
          border: 1.5px solid transparent; box-sizing: border-box; }
#details { font-size: 12px; white-space: pre-wrap; background: #fff; border: 1px solid #ddd; padding: 4px 6px;
           min-height: 2.5em; }
#events { list-style: none; padding: 0; margin: 0; max-height: 340px; overflow-y: auto; font-size: 12px;
          border: 1px solid #ddd; background: #fff; }
#events li { padding: 2px 6px; cursor: pointer; border-bottom: 1px solid #eee; }
#events li:hover { background: #eef4ff; }
#events li.sel { background: #ffe9a8; }
#events li.gone { color: #888; }
#events li b { display: inline-block; min-width: 68px; }
#events .detail { color: #555; }
.ev-discover b, .ev-find b { color: #2c7a2c; }
.ev-reacquire b { color: #1f5fa0; }
.ev-lose b { color: #b06000; }
.ev-destroy b, .ev-merge b { color: #b00000; }
.ev-relabel b { color: #7040a0; }
#errors { color: #b00; }
#drawn, #drawn-edges, #labels, #hidden-labels { display: none; }
</style>
<script>
window.replayErrors = [];
window.onerror = function (message, source, line) {
  window.replayErrors.push(String(message) + ' (line ' + line + ')');
  var e = document.getElementById('errors');
  if (e) e.textContent = window.replayErrors.join('\n');
  return false;
};
</script>
</head>
<body>
<h2 id="title"></h2>
<div id="controls">
  <button id="play" type="button" title="space">Play</button>
  <button id="prev" type="button" title="left arrow">&#9664;</button>
  <button id="next" type="button" title="right arrow">&#9654;</button>
  <input id="slider" type="range" min="0" max="0" value="0">
  <span id="info"></span>
</div>
<div id="toggles">
  <label><input type="checkbox" id="show-edges" checked> context edges</label>
  <label><input type="checkbox" id="show-labels" checked> labels</label>
  <label><input type="checkbox" id="show-outofview" checked> out-of-view anchors</label>
  <span class="keys">keys: &larr; &rarr; step, Home / End first / last frame, space play / pause;
    hover an anchor for its details, click it or an event to select it</span>
</div>
<div id="main">
  <div id="stage">
    <canvas id="view"></canvas>
    <div id="tip" hidden></div>
  </div>
  <div id="side">
    <div id="legend">
      <div class="truth-only"><i class="swatch" style="background:rgba(44,160,44,0.55);border-color:#2ca02c"></i>label correct (truth agrees)</div>
      <div class="truth-only"><i class="swatch" style="background:rgba(214,39,40,0.6);border-color:#d62728"></i>label wrong (shown as label &ne; truth)</div>
      <div class="truth-only"><i class="swatch" style="background:rgba(148,103,189,0.55);border-color:#9467bd"></i>artifact (no real object)</div>
      <div><i class="swatch" style="background:rgba(31,119,180,0.55);border-color:#1f77b4"></i>tracked, no verdict<span class="truth-only"> (no truth or no label yet)</span></div>
      <div><i class="swatch" style="background:rgba(170,170,170,0.55);border-color:#777"></i>untracked, no verdict</div>
      <div><i class="swatch" style="background:#fff;border:1.5px dashed #444"></i>dashed outline: untracked</div>
      <div><i class="swatch" style="background:#fff;border:3px solid #000"></i>selected anchor</div>
      <div><i class="swatch" style="background:rgba(170,170,170,0.33);border-color:rgba(119,119,119,0.6)"></i>faded: out of view</div>
      <div><i class="swatch" style="height:3px;background:rgba(110,110,110,0.6)"></i>context edge (scene graph)</div>
      <div><i class="swatch" style="background:rgba(255,200,0,0.35)"></i>camera field of view</div>
      <div><i class="swatch" style="background:#e8dcc0"></i>table</div>
      <div id="no-truth" hidden>The recording has no truth: colours show tracked / untracked only.</div>
    </div>
    <h3>Selected</h3>
    <div id="details">none (click an anchor or an event)</div>
    <h3>Events of this frame <span id="events-count"></span></h3>
    <ol id="events"></ol>
  </div>
</div>
<pre id="errors"></pre>
<div id="drawn" data-frame=""></div>
<div id="drawn-edges"></div>
<div id="labels" data-frame=""></div>
<div id="hidden-labels"></div>
)HTML";

constexpr const char* kPageTail = R"HTML(
<script>
(function () {
  var data;
  try {
    data = JSON.parse(document.getElementById('replay-data').textContent);
  } catch (err) {
    data = {};
  }
  if (!data || typeof data !== 'object') data = {};
  var frames = Array.isArray(data.frames) ? data.frames : [];
  var title = typeof data.title === 'string' ? data.title : 'anchoring replay';
  document.getElementById('title').textContent = title;
  document.title = title;

  function finite(v) { return typeof v === 'number' && isFinite(v); }
  function isPoint(p) { return Array.isArray(p) && p.length >= 2 && finite(p[0]) && finite(p[1]); }
  function points(list) { return Array.isArray(list) ? list.filter(isPoint) : []; }
  // Every frame in one shape, whatever the file holds.
  frames = frames.filter(function (f) { return f && typeof f === 'object'; }).map(function (f) {
    var anchors = (Array.isArray(f.anchors) ? f.anchors : []).filter(function (a) {
      return a && typeof a === 'object' && points(a.corners).length >= 3;
    }).map(function (a) {
      return {
        id: a.id, symbol: String(a.symbol === undefined ? a.id : a.symbol),
        label: typeof a.label === 'string' ? a.label : '', p: finite(a.p) ? a.p : 0,
        tracked: a.tracked === true, in_view: a.in_view !== false,
        truth: typeof a.truth === 'string' ? a.truth : '', artifact: a.artifact === true,
        corners: points(a.corners)
      };
    });
    var fov = points(f.fov);
    return {
      frame: finite(f.frame) ? f.frame : 0, stamp: finite(f.stamp) ? f.stamp : 0,
      detections: finite(f.detections) ? f.detections : 0,
      camera: isPoint(f.camera) ? f.camera : null, fov: fov.length === 2 ? fov : null,
      table: points(f.table), anchors: anchors,
      edges: (Array.isArray(f.edges) ? f.edges : []).filter(function (e) { return Array.isArray(e) && e.length === 2; }),
      events: (Array.isArray(f.events) ? f.events : []).filter(function (e) { return e && typeof e === 'object'; })
    };
  });
  var hasTruth = frames.some(function (f) {
    return f.anchors.some(function (a) { return a.truth !== '' || a.artifact; });
  });
  Array.prototype.forEach.call(document.querySelectorAll('.truth-only'), function (e) { e.hidden = !hasTruth; });
  document.getElementById('no-truth').hidden = hasTruth;

  var W = 900, H = 640;
  var canvas = document.getElementById('view');
  var dpr = window.devicePixelRatio || 1;
  canvas.width = Math.round(W * dpr); canvas.height = Math.round(H * dpr);
  canvas.style.width = W + 'px'; canvas.style.height = H + 'px';
  var ctx = canvas.getContext('2d');
  var slider = document.getElementById('slider');
  var info = document.getElementById('info');
  var tip = document.getElementById('tip');
  var details = document.getElementById('details');
  var eventList = document.getElementById('events');
  var boxes = {edges: document.getElementById('show-edges'), labels: document.getElementById('show-labels'),
               outofview: document.getElementById('show-outofview')};
  slider.max = Math.max(0, frames.length - 1);

  // One view for all frames: the bounds of every table and anchor (the
  // camera's only when there is neither); a camera outside the view is
  // marked at the border.
  var minx = Infinity, miny = Infinity, maxx = -Infinity, maxy = -Infinity;
  function grow(p) {
    minx = Math.min(minx, p[0]); maxx = Math.max(maxx, p[0]);
    miny = Math.min(miny, p[1]); maxy = Math.max(maxy, p[1]);
  }
  frames.forEach(function (f) {
    f.table.forEach(grow);
    f.anchors.forEach(function (a) { a.corners.forEach(grow); });
  });
  if (!isFinite(minx)) frames.forEach(function (f) { if (f.camera) grow(f.camera); });
  if (!isFinite(minx)) { minx = -1; miny = -1; maxx = 1; maxy = 1; }
  var margin = 0.25;
  minx -= margin; miny -= margin; maxx += margin; maxy += margin;
  var scale = Math.min(W / Math.max(maxx - minx, 1e-6), H / Math.max(maxy - miny, 1e-6));
  // Centre the map in the canvas.
  var ox = (W - (maxx - minx) * scale) / 2, oy = (H - (maxy - miny) * scale) / 2;
  function X(p) { return ox + (p[0] - minx) * scale; }
  function Y(p) { return H - oy - (p[1] - miny) * scale; }  // map y up

  function polygon(pts) {
    ctx.beginPath();
    pts.forEach(function (p, i) { if (i === 0) ctx.moveTo(X(p), Y(p)); else ctx.lineTo(X(p), Y(p)); });
    ctx.closePath();
  }
  function centre(a) {
    var x = 0, y = 0;
    a.corners.forEach(function (p) { x += p[0]; y += p[1]; });
    return [x / a.corners.length, y / a.corners.length];
  }
  function screenBox(a) {
    var b = {x0: Infinity, y0: Infinity, x1: -Infinity, y1: -Infinity};
    a.corners.forEach(function (p) {
      b.x0 = Math.min(b.x0, X(p)); b.x1 = Math.max(b.x1, X(p));
      b.y0 = Math.min(b.y0, Y(p)); b.y1 = Math.max(b.y1, Y(p));
    });
    return b;
  }

  // The verdict of an anchor's label against the recording's truth.
  function verdict(a) {
    if (a.artifact) return 'artifact';
    if (a.truth !== '' && a.label !== '') return a.truth === a.label ? 'correct' : 'wrong';
    return a.tracked ? 'tracked' : 'untracked';
  }
  var kFill = {correct: 'rgba(44,160,44,0.55)', wrong: 'rgba(214,39,40,0.6)', artifact: 'rgba(148,103,189,0.55)',
               tracked: 'rgba(31,119,180,0.55)', untracked: 'rgba(170,170,170,0.55)'};
  var kStroke = {correct: '#2ca02c', wrong: '#d62728', artifact: '#9467bd', tracked: '#1f77b4', untracked: '#777777'};
  var kPriority = {wrong: 0, artifact: 1, correct: 2, tracked: 2, untracked: 3};
  function labelText(a) {
    var t = a.symbol + (a.label ? ': ' + a.label : '');
    var v = verdict(a);
    if (v === 'wrong') t += ' \u2260 ' + a.truth;
    else if (v === 'artifact') t += ' (artifact)';
    return t;
  }
  function describe(a) {
    var lines = [a.symbol + ' (anchor #' + a.id + ')'];
    lines.push('label: ' + (a.label ? a.label + ' (p ' + a.p.toFixed(2) + ')' : 'none yet'));
    if (a.artifact) lines.push('truth: artifact');
    else if (a.truth) lines.push('truth: ' + a.truth + (a.label ? (a.truth === a.label ? ' (correct)' : ' (wrong)') : ''));
    else lines.push('truth: unknown');
    lines.push((a.tracked ? 'tracked' : 'untracked') + ', ' + (a.in_view ? 'in view' : 'out of view'));
    var c = centre(a);
    lines.push('centre: x ' + c[0].toFixed(2) + ' m, y ' + c[1].toFixed(2) + ' m');
    return lines.join('\n');
  }

  function overlaps(a, b) { return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h; }
  function overlapsAny(r, list) {
    for (var i = 0; i < list.length; ++i) if (overlaps(r, list[i])) return true;
    return false;
  }
  var kLabelH = 15;
  // Distances (px) of the rings of candidate places around a box; places
  // beyond the first get a leader line.
  var kRings = [3, 12, 26, 44, 68, 96];
  function candidates(b, w, d) {
    var h = kLabelH, cx = (b.x0 + b.x1) / 2, cy = (b.y0 + b.y1) / 2;
    return [[b.x1 + d, b.y0 - d - h], [b.x1 + d, cy - h / 2], [cx - w / 2, b.y0 - d - h], [b.x0 - d - w, b.y0 - d - h],
            [b.x0 - d - w, cy - h / 2], [b.x0 - d - w, b.y1 + d], [cx - w / 2, b.y1 + d], [b.x1 + d, b.y1 + d]]
      .map(function (p) { return {x: Math.round(p[0]), y: Math.round(p[1]), w: w, h: h}; });
  }
  // Whether r, grown by m px on each side, holds the point p.
  function covers(r, p, m) {
    return p[0] >= r.x - m && p[0] <= r.x + r.w + m && p[1] >= r.y - m && p[1] <= r.y + r.h + m;
  }
  // Labels keep this far (px) from an anchor's centre: the pointer's pixel
  // there is never under a label.
  var kCentreClearance = 2;
  function coversAny(r, list) {
    for (var i = 0; i < list.length; ++i) if (covers(r, list[i], kCentreClearance)) return true;
    return false;
  }
  // Greedy placement in priority order: the first candidate (nearest ring
  // first) that stays in the canvas, overlaps no placed label and no
  // reserved area and comes within kCentreClearance of no anchor's centre
  // (every anchor stays in sight and under the pointer there); first among
  // those that also cover no box, then any. A label without a free place is
  // hidden (shown on hover).
  function placeLabels(items, reserved, boxRects, centres) {
    var placed = [], hidden = [], taken = reserved.slice();
    items.forEach(function (it) {
      var found = null;
      for (var pass = 0; pass < 2 && !found; ++pass) {
        for (var r = 0; r < kRings.length && !found; ++r) {
          var cs = candidates(it.box, it.w, kRings[r]);
          for (var c = 0; c < cs.length; ++c) {
            var rect = cs[c];
            if (rect.x < 0 || rect.y < 0 || rect.x + rect.w > W || rect.y + rect.h > H) continue;
            if (overlapsAny(rect, taken) || coversAny(rect, centres)) continue;
            if (pass === 0 && overlapsAny(rect, boxRects)) continue;
            found = {rect: rect, leader: r > 0};
            break;
          }
        }
      }
      if (found) {
        taken.push(found.rect);
        placed.push({a: it.a, text: it.text, box: it.box, rect: found.rect, leader: found.leader});
      } else {
        hidden.push(it.a);
      }
    });
    return {placed: placed, hidden: hidden};
  }

  var state = {index: 0, selected: null, edges: true, labels: true, outofview: true};
  var current = {labels: [], anchors: []};  // what the last draw placed, for hover and clicks

  function niceLength(target) {
    var steps = [0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5, 1, 2, 5, 10, 20, 50, 100];
    var best = steps[0];
    steps.forEach(function (s) { if (s <= target) best = s; });
    return best;
  }
  function arrow(x0, y0, x1, y1) {
    var ang = Math.atan2(y1 - y0, x1 - x0);
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - 8 * Math.cos(ang - 0.4), y1 - 8 * Math.sin(ang - 0.4));
    ctx.lineTo(x1 - 8 * Math.cos(ang + 0.4), y1 - 8 * Math.sin(ang + 0.4));
    ctx.closePath(); ctx.fill();
  }
  // Map axes (bottom left) and scale bar (bottom right); returns the areas
  // they take, which labels keep clear of.
  var kAxes = {x: 6, y: H - 66, w: 68, h: 60};
  function drawAxesAndScale() {
    ctx.save();
    ctx.strokeStyle = '#222'; ctx.fillStyle = '#222'; ctx.lineWidth = 1.5;
    ctx.font = '12px sans-serif'; ctx.textBaseline = 'middle';
    var ax = kAxes.x + 12, ay = kAxes.y + kAxes.h - 12;
    arrow(ax, ay, ax + 40, ay);
    arrow(ax, ay, ax, ay - 40);
    ctx.fillText('x', ax + 44, ay);
    ctx.fillText('y', ax - 4, ay - 48);
    var metres = niceLength(110 / scale);
    var len = metres * scale;
    var text = String(metres) + ' m';
    var tw = ctx.measureText(text).width;
    var sx1 = W - 12, sx0 = sx1 - len, sy = H - 14;
    ctx.fillStyle = 'rgba(255,255,255,0.8)';
    ctx.fillRect(sx0 - 6, sy - 22, len + 12, 30);
    ctx.fillStyle = '#222';
    ctx.beginPath(); ctx.moveTo(sx0, sy - 5); ctx.lineTo(sx0, sy); ctx.lineTo(sx1, sy); ctx.lineTo(sx1, sy - 5); ctx.stroke();
    ctx.fillText(text, (sx0 + sx1) / 2 - tw / 2, sy - 13);
    // The map origin, where it is in view.
    var o = [0, 0];
    if (X(o) > 0 && X(o) < W && Y(o) > 0 && Y(o) < H) {
      ctx.strokeStyle = 'rgba(0,0,0,0.6)'; ctx.lineWidth = 1;
      ctx.beginPath(); ctx.moveTo(X(o) - 6, Y(o)); ctx.lineTo(X(o) + 6, Y(o));
      ctx.moveTo(X(o), Y(o) - 6); ctx.lineTo(X(o), Y(o) + 6); ctx.stroke();
    }
    ctx.restore();
    return [kAxes, {x: Math.floor(sx0 - 6), y: sy - 22, w: Math.ceil(len + 12), h: 30}];
  }

  function anchorById(f, id) {
    for (var i = 0; i < f.anchors.length; ++i) if (f.anchors[i].id === id) return f.anchors[i];
    return null;
  }

  function draw() {
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, W, H);
    var drawn = document.getElementById('drawn');
    var labelsOut = document.getElementById('labels');
    current = {labels: [], anchors: []};
    if (frames.length === 0) {
      info.textContent = 'no frames';
      drawn.setAttribute('data-frame', ''); drawn.textContent = '';
      labelsOut.setAttribute('data-frame', ''); labelsOut.textContent = '';
      document.getElementById('drawn-edges').textContent = '0';
      document.getElementById('hidden-labels').textContent = '';
      eventList.textContent = '';
      drawAxesAndScale();
      return;
    }
    var f = frames[state.index];
    if (f.table.length > 0) {
      polygon(f.table);
      ctx.fillStyle = '#e8dcc0'; ctx.fill();
      ctx.strokeStyle = '#8c7a50'; ctx.lineWidth = 2; ctx.stroke();
    }
    if (f.camera && f.fov) {
      polygon([f.camera, f.fov[0], f.fov[1]]);
      ctx.fillStyle = 'rgba(255,200,0,0.18)'; ctx.fill();
      ctx.strokeStyle = 'rgba(200,150,0,0.8)'; ctx.lineWidth = 1; ctx.stroke();
    }
    if (f.camera) {
      var cx = X(f.camera), cy = Y(f.camera);
      var outside = cx < 0 || cx > W || cy < 0 || cy > H;
      cx = Math.max(8, Math.min(W - 8, cx)); cy = Math.max(8, Math.min(H - 8, cy));
      ctx.beginPath(); ctx.arc(cx, cy, 5, 0, 2 * Math.PI);
      if (outside) { ctx.strokeStyle = '#c08000'; ctx.lineWidth = 2; ctx.stroke(); }
      else { ctx.fillStyle = '#c08000'; ctx.fill(); }
    }
    var shown = f.anchors.filter(function (a) { return state.outofview || a.in_view; });
    var byId = {};
    shown.forEach(function (a) { byId[a.id] = a; });
    var edgeCount = 0;
    if (state.edges) {
      ctx.strokeStyle = 'rgba(110,110,110,0.45)'; ctx.lineWidth = 1;
      f.edges.forEach(function (e) {
        var a = byId[e[0]], b = byId[e[1]];
        if (!a || !b) return;
        var p = centre(a), q = centre(b);
        ctx.beginPath(); ctx.moveTo(X(p), Y(p)); ctx.lineTo(X(q), Y(q)); ctx.stroke();
        ++edgeCount;
      });
    }
    var ids = [], counts = {correct: 0, wrong: 0, artifact: 0};
    shown.forEach(function (a) {
      var v = verdict(a);
      if (counts[v] !== undefined) ++counts[v];
      ctx.save();
      if (!a.in_view) ctx.globalAlpha = 0.6;
      polygon(a.corners);
      ctx.fillStyle = kFill[v]; ctx.fill();
      ctx.strokeStyle = kStroke[v]; ctx.lineWidth = 1.5;
      if (!a.tracked) ctx.setLineDash([4, 3]);
      ctx.stroke();
      ctx.restore();
      ids.push(a.id);
      current.anchors.push(a);
    });
    var sel = state.selected === null ? null : byId[state.selected] || null;
    if (sel) {
      polygon(sel.corners);
      ctx.strokeStyle = '#ffffff'; ctx.lineWidth = 6; ctx.stroke();
      ctx.strokeStyle = '#000000'; ctx.lineWidth = 3; ctx.stroke();
    }
    var reserved = drawAxesAndScale();

    var hiddenIds = [];
    if (state.labels) {
      ctx.font = '12px sans-serif';
      var boxRects = shown.map(function (a) {
        var b = screenBox(a);
        return {x: b.x0, y: b.y0, w: b.x1 - b.x0, h: b.y1 - b.y0};
      });
      var items = shown.map(function (a) {
        var text = labelText(a);
        return {a: a, text: text, box: screenBox(a), w: Math.ceil(ctx.measureText(text).width) + 6};
      });
      items.sort(function (p, q) {
        var sp = p.a === sel ? -1 : kPriority[verdict(p.a)], sq = q.a === sel ? -1 : kPriority[verdict(q.a)];
        if (sp !== sq) return sp - sq;
        return String(p.a.id) < String(q.a.id) ? -1 : String(p.a.id) > String(q.a.id) ? 1 : 0;
      });
      var centres = shown.map(function (a) { var c = centre(a); return [X(c), Y(c)]; });
      var placement = placeLabels(items, reserved, boxRects, centres);
      ctx.textBaseline = 'middle';
      placement.placed.forEach(function (l) {
        var r = l.rect, b = l.box;
        if (l.leader) {
          var px = Math.max(b.x0, Math.min(r.x + r.w / 2, b.x1)), py = Math.max(b.y0, Math.min(r.y + r.h / 2, b.y1));
          var qx = Math.max(r.x, Math.min(px, r.x + r.w)), qy = Math.max(r.y, Math.min(py, r.y + r.h));
          ctx.strokeStyle = 'rgba(40,40,40,0.7)'; ctx.lineWidth = 1;
          ctx.beginPath(); ctx.moveTo(px, py); ctx.lineTo(qx, qy); ctx.stroke();
        }
        ctx.fillStyle = 'rgba(255,255,255,0.88)';
        ctx.fillRect(r.x, r.y, r.w, r.h);
        ctx.strokeStyle = kStroke[verdict(l.a)]; ctx.lineWidth = l.a === sel ? 2 : 1;
        ctx.strokeRect(r.x + 0.5, r.y + 0.5, r.w - 1, r.h - 1);
        ctx.fillStyle = '#111';
        ctx.fillText(l.text, r.x + 3, r.y + r.h / 2 + 0.5);
      });
      current.labels = placement.placed;
      hiddenIds = placement.hidden.map(function (a) { return a.id; });
    }

    drawn.setAttribute('data-frame', String(f.frame));
    drawn.textContent = ids.join(' ');
    document.getElementById('drawn-edges').textContent = String(edgeCount);
    labelsOut.setAttribute('data-frame', String(f.frame));
    labelsOut.textContent = current.labels.map(function (l) {
      return [l.a.id, l.rect.x, l.rect.y, l.rect.w, l.rect.h].join(' ');
    }).join(';');
    document.getElementById('hidden-labels').textContent = hiddenIds.join(' ');

    var tracked = f.anchors.filter(function (a) { return a.tracked; }).length;
    var text = 'frame ' + f.frame + ' (t = ' + f.stamp.toFixed(1) + ' s, ' + (state.index + 1) + ' / ' + frames.length +
        '): ' + f.anchors.length + ' anchors, ' + tracked + ' tracked, ' + f.edges.length + ' context edges, ' +
        f.detections + ' detections';
    if (hasTruth) text += '; labels ' + counts.correct + ' correct, ' + counts.wrong + ' wrong, ' + counts.artifact + ' artifacts';
    if (hiddenIds.length > 0) {
      text += '; ' + hiddenIds.length + (hiddenIds.length === 1 ? ' label' : ' labels') + ' without room (hover to see)';
    }
    info.textContent = text;
    listEvents(f);
    showDetails(f);
  }

  function listEvents(f) {
    eventList.textContent = '';
    document.getElementById('events-count').textContent = '(' + f.events.length + ')';
    f.events.forEach(function (e) {
      var li = document.createElement('li');
      var kind = String(e.kind);
      var target = kind === 'merge' && e.into !== undefined ? e.into : e.anchor;
      li.setAttribute('data-anchor', String(e.anchor));
      li.setAttribute('data-kind', kind);
      li.className = 'ev-' + kind.replace(/[^a-z]/g, '');
      if (!anchorById(f, target)) li.className += ' gone';
      if (state.selected !== null && (target === state.selected || e.anchor === state.selected)) li.className += ' sel';
      var b = document.createElement('b');
      b.textContent = kind;
      li.appendChild(b);
      var where = finite(e.frame) && e.frame >= 0 && e.frame !== f.frame ? ' [frame ' + e.frame + ']'
                  : (finite(e.frame) && e.frame < 0 ? ' [fluent]' : '');
      li.appendChild(document.createTextNode(' ' + String(e.symbol) + ' #' + String(e.anchor) + where + ' '));
      var d = document.createElement('span');
      d.className = 'detail';
      d.textContent = e.detail ? String(e.detail) : '';
      li.appendChild(d);
      li.addEventListener('click', function () { select(target); });
      eventList.appendChild(li);
    });
  }

  function showDetails(f) {
    if (state.selected === null) { details.textContent = 'none (click an anchor or an event)'; return; }
    var a = anchorById(f, state.selected);
    var mine = f.events.filter(function (e) { return e.anchor === state.selected || e.into === state.selected; });
    var text = a ? describe(a) : 'anchor #' + state.selected + ': not in this frame';
    if (a && !state.outofview && !a.in_view) text += '\n(hidden: out of view)';
    if (mine.length > 0) {
      text += '\nevents: ' + mine.map(function (e) { return e.kind + (e.detail ? ' (' + e.detail + ')' : ''); }).join('; ');
    }
    details.textContent = text;
  }

  function writeHash() {
    if (frames.length === 0 || !window.history || !window.history.replaceState) return;
    var parts = ['frame=' + frames[state.index].frame];
    if (!state.edges) parts.push('edges=0');
    if (!state.labels) parts.push('labels=0');
    if (!state.outofview) parts.push('outofview=0');
    if (state.selected !== null) parts.push('select=' + state.selected);
    try { window.history.replaceState(null, '', '#' + parts.join('&')); } catch (err) { /* file: URLs may refuse */ }
  }
  function go(index) {
    if (frames.length === 0) return;
    state.index = Math.max(0, Math.min(frames.length - 1, index));
    slider.value = state.index;
    draw();
    writeHash();
  }
  function select(id) {
    state.selected = id === undefined ? null : id;
    draw();
    writeHash();
  }

  // #frame=N selects the recorded frame whose frame number is N (or the
  // nearest earlier one).
  function indexOfFrame(n) {
    var best = 0;
    for (var i = 0; i < frames.length; ++i) if (frames[i].frame <= n) best = i;
    return best;
  }
  function readHash() {
    var opts = {};
    String(window.location.hash || '').replace(/^#/, '').split('&').forEach(function (kv) {
      var i = kv.indexOf('=');
      if (i > 0) opts[decodeURIComponent(kv.slice(0, i))] = decodeURIComponent(kv.slice(i + 1));
    });
    if (/^\d+$/.test(opts.frame || '')) state.index = indexOfFrame(parseInt(opts.frame, 10));
    ['edges', 'labels', 'outofview'].forEach(function (k) {
      if (opts[k] === '0' || opts[k] === '1') state[k] = opts[k] === '1';
      boxes[k].checked = state[k];
    });
    if (/^-?\d+$/.test(opts.select || '')) state.selected = parseInt(opts.select, 10);
    return opts;
  }

  var timer = null;
  var play = document.getElementById('play');
  function togglePlay() {
    if (timer) { clearInterval(timer); timer = null; play.textContent = 'Play'; return; }
    play.textContent = 'Pause';
    timer = setInterval(function () { go(state.index + 1 >= frames.length ? 0 : state.index + 1); }, 100);
  }
  play.addEventListener('click', togglePlay);
  document.getElementById('prev').addEventListener('click', function () { go(state.index - 1); });
  document.getElementById('next').addEventListener('click', function () { go(state.index + 1); });
  slider.addEventListener('input', function () { go(parseInt(slider.value, 10) || 0); });
  ['edges', 'labels', 'outofview'].forEach(function (k) {
    boxes[k].addEventListener('change', function () { state[k] = boxes[k].checked; draw(); writeHash(); });
  });
  document.addEventListener('keydown', function (ev) {
    var k = ev.key;
    // The focused slider steps by itself on arrows, Home and End.
    var native = ev.target === slider;
    if (k === 'ArrowRight' || k === 'Right') { if (!native) go(state.index + 1); }
    else if (k === 'ArrowLeft' || k === 'Left') { if (!native) go(state.index - 1); }
    else if (k === 'Home') { if (!native) go(0); }
    else if (k === 'End') { if (!native) go(frames.length - 1); }
    else if (k === ' ' || k === 'Spacebar') togglePlay();
    else return;
    if (!native) ev.preventDefault();
  });

  // Hover: the label or anchor under the pointer, with its details.
  function pointInPolygon(x, y, pts) {
    var inside = false;
    for (var i = 0, j = pts.length - 1; i < pts.length; j = i++) {
      var xi = X(pts[i]), yi = Y(pts[i]), xj = X(pts[j]), yj = Y(pts[j]);
      if ((yi > y) !== (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) inside = !inside;
    }
    return inside;
  }
  // A label under the pointer names its anchor; otherwise, of the boxes under
  // it, the one whose centre is nearest (the topmost on a tie), so that
  // pointing at the middle of a box that others overlap still finds it.
  function anchorAt(x, y) {
    for (var i = current.labels.length - 1; i >= 0; --i) {
      if (covers(current.labels[i].rect, [x, y], 0)) return current.labels[i].a;
    }
    var best = null, bestDistance = Infinity;
    for (var j = current.anchors.length - 1; j >= 0; --j) {
      var a = current.anchors[j];
      if (!pointInPolygon(x, y, a.corners)) continue;
      var c = centre(a), d = Math.pow(X(c) - x, 2) + Math.pow(Y(c) - y, 2);
      if (d < bestDistance) { best = a; bestDistance = d; }
    }
    return best;
  }
  function pointer(ev) {
    var r = canvas.getBoundingClientRect();
    return [ev.clientX - r.left, ev.clientY - r.top];
  }
  canvas.addEventListener('mousemove', function (ev) {
    var p = pointer(ev), a = anchorAt(p[0], p[1]);
    if (!a) { tip.hidden = true; canvas.style.cursor = ''; return; }
    canvas.style.cursor = 'pointer';
    tip.textContent = labelText(a) + '\n' + describe(a);
    tip.hidden = false;
    tip.style.left = Math.min(p[0] + 14, W - 200) + 'px';
    tip.style.top = Math.min(p[1] + 14, H - 90) + 'px';
  });
  canvas.addEventListener('mouseleave', function () { tip.hidden = true; });
  canvas.addEventListener('click', function (ev) {
    var p = pointer(ev), a = anchorAt(p[0], p[1]);
    select(a ? a.id : null);
  });
  window.addEventListener('hashchange', function () { readHash(); slider.value = state.index; draw(); });

  var opts = readHash();
  slider.value = state.index;
  draw();
  // keys=K1,K2,...: keys pressed once the page is drawn (for tests and links).
  if (opts.keys) {
    opts.keys.split(',').forEach(function (k) {
      document.body.dispatchEvent(new KeyboardEvent('keydown', {key: k === 'Space' ? ' ' : k, bubbles: true}));
    });
  }
})();
</script>
</body>
</html>
)HTML";

nlohmann::json point(const Eigen::Vector2d& p) {
  // Millimetre precision keeps the page small.
  return nlohmann::json::array({std::round(p.x() * 1000.0) / 1000.0, std::round(p.y() * 1000.0) / 1000.0});
}

std::string category_name(int c, const std::vector<std::string>& categories) {
  return c >= 0 && c < static_cast<int>(categories.size()) ? categories[static_cast<std::size_t>(c)] : "?";
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// What decided the event, in a few words for the event panel.
std::string event_detail(const Event& e, const std::vector<std::string>& categories) {
  std::string d;
  auto add = [&](const std::string& part) {
    if (part.empty()) return;
    if (!d.empty()) d += ", ";
    d += part;
  };
  if (e.track_id) add("track " + std::to_string(*e.track_id));
  if (e.detection >= 0) add("detection " + std::to_string(e.detection));
  switch (e.kind) {
    case EventKind::kReacquire:
    case EventKind::kDiscover:
      if (e.returning) add("returning track");
      if (std::isfinite(e.similarity)) add("s = " + fixed(e.similarity, 2));
      if (e.proposed_anchor >= 0 && e.kind == EventKind::kDiscover)
        add("proposed #" + std::to_string(e.proposed_anchor));
      add(std::to_string(e.candidates) + (e.candidates == 1 ? " candidate" : " candidates"));
      break;
    case EventKind::kDestroy:
      if (e.unseen_views > 0)
        add(std::to_string(e.unseen_views) + " unseen views");
      else if (e.points_inside >= 0)
        add(std::to_string(e.points_inside) + " points inside < " + std::to_string(e.removal_threshold));
      break;
    case EventKind::kLose:
      if (e.unseen_views > 0) add(std::to_string(e.unseen_views) + " unseen views");
      break;
    case EventKind::kMerge: add("into #" + std::to_string(e.merged_into)); break;
    case EventKind::kRelabel:
      add((e.old_category >= 0 ? category_name(e.old_category, categories) : std::string("none")) + " -> " +
          category_name(e.new_category, categories) +
          (std::isfinite(e.probability) ? " (p " + fixed(e.probability, 2) + ")" : ""));
      break;
    case EventKind::kFind:
      if (e.new_category >= 0) add(category_name(e.new_category, categories));
      break;
    default: break;
  }
  return d;
}

nlohmann::json frame_json(const ReplayFrame& f, const std::vector<std::string>& categories) {
  nlohmann::json j;
  j["frame"] = f.frame;
  j["stamp"] = f.stamp;
  j["detections"] = f.detections;
  j["camera"] = point(f.camera);
  j["fov"] = nlohmann::json::array({point(f.fov_edges[0]), point(f.fov_edges[1])});
  j["table"] = nlohmann::json::array();
  for (const auto& p : f.table) j["table"].push_back(point(p));
  j["anchors"] = nlohmann::json::array();
  for (const auto& a : f.anchors) {
    nlohmann::json ja;
    ja["id"] = a.id;
    ja["symbol"] = a.symbol;
    ja["label"] = a.label;
    ja["p"] = std::isfinite(a.probability) ? std::round(a.probability * 1000.0) / 1000.0 : 0.0;
    ja["tracked"] = a.tracked;
    ja["in_view"] = a.in_view;
    if (!a.truth.empty()) ja["truth"] = a.truth;
    if (a.artifact) ja["artifact"] = true;
    ja["corners"] = nlohmann::json::array();
    for (const auto& c : a.corners) ja["corners"].push_back(point(c));
    j["anchors"].push_back(std::move(ja));
  }
  j["edges"] = nlohmann::json::array();
  for (const auto& [a, b] : f.edges) j["edges"].push_back(nlohmann::json::array({a, b}));
  j["events"] = nlohmann::json::array();
  for (const auto& e : f.events) {
    nlohmann::json je;
    je["kind"] = to_string(e.kind);
    je["frame"] = e.frame;
    je["anchor"] = e.anchor;
    je["symbol"] = e.symbol;
    if (e.kind == EventKind::kMerge) je["into"] = e.merged_into;
    je["detail"] = event_detail(e, categories);
    j["events"].push_back(std::move(je));
  }
  return j;
}

// Whether p lies in the triangle (a, b, c), either orientation.
bool in_triangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                 const Eigen::Vector2d& c) {
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return (u.x() - o.x()) * (v.y() - o.y()) - (u.y() - o.y()) * (v.x() - o.x());
  };
  const double d1 = cross(a, b, p), d2 = cross(b, c, p), d3 = cross(c, a, p);
  const bool negative = d1 < 0 || d2 < 0 || d3 < 0;
  const bool positive = d1 > 0 || d2 > 0 || d3 > 0;
  return !(negative && positive);
}

// The drawing of the PNG: the page's colours, label placement, axes and
// scale bar (kPageTail), in cairo.
enum class Verdict { kCorrect, kWrong, kArtifact, kTracked, kUntracked };

Verdict verdict(const ReplayAnchor& a) {
  if (a.artifact) return Verdict::kArtifact;
  if (!a.truth.empty() && !a.label.empty()) return a.truth == a.label ? Verdict::kCorrect : Verdict::kWrong;
  return a.tracked ? Verdict::kTracked : Verdict::kUntracked;
}

struct Colour {
  double r, g, b, fill_alpha;
};

// Indexed by Verdict.
constexpr Colour kColours[] = {{44 / 255.0, 160 / 255.0, 44 / 255.0, 0.55},
                               {214 / 255.0, 39 / 255.0, 40 / 255.0, 0.6},
                               {148 / 255.0, 103 / 255.0, 189 / 255.0, 0.55},
                               {31 / 255.0, 119 / 255.0, 180 / 255.0, 0.55},
                               {119 / 255.0, 119 / 255.0, 119 / 255.0, 0.4}};

const Colour& colour(Verdict v) { return kColours[static_cast<int>(v)]; }

std::string label_text(const ReplayAnchor& a) {
  std::string t = a.symbol + (a.label.empty() ? "" : ": " + a.label);
  const Verdict v = verdict(a);
  if (v == Verdict::kWrong) t += " \u2260 " + a.truth;
  if (v == Verdict::kArtifact) t += " (artifact)";
  return t;
}

struct Rect {
  double x, y, w, h;
};

bool overlaps(const Rect& a, const Rect& b) {
  return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

bool overlaps_any(const Rect& r, const std::vector<Rect>& list) {
  return std::any_of(list.begin(), list.end(), [&](const Rect& q) { return overlaps(r, q); });
}

struct PlacedLabel {
  std::size_t anchor;  // index into the frame's anchors
  Rect rect;
  bool leader;  // drawn away from the box, with a leader line
};

// Whether r, grown by the page's centre clearance (2 px) on each side, holds p.
bool covers(const Rect& r, const Eigen::Vector2d& p) {
  constexpr double m = 2;
  return p.x() >= r.x - m && p.x() <= r.x + r.w + m && p.y() >= r.y - m && p.y() <= r.y + r.h + m;
}

// Greedy placement (docs/anchoring/replay.md): anchors by priority (wrong,
// artifact, the others, untracked last; ties by id) try 8 places on rings
// around their screen box, nearest ring first; a place must stay inside the
// image, overlap no placed label and no reserved area and come no nearer
// than 2 px to any anchor's centre, and one covering no box is preferred.
// Anchors without a free place get no label.
std::vector<PlacedLabel> place_labels(const std::vector<ReplayAnchor>& anchors, const std::vector<Rect>& boxes,
                                      const std::vector<Eigen::Vector2d>& centres, const std::vector<double>& widths,
                                      const std::vector<Rect>& reserved, int width, int height) {
  constexpr double kLabelH = 15;
  constexpr double kRings[] = {3, 12, 26, 44, 68, 96};
  auto priority = [&](std::size_t i) {
    switch (verdict(anchors[i])) {
      case Verdict::kWrong: return 0;
      case Verdict::kArtifact: return 1;
      case Verdict::kUntracked: return 3;
      default: return 2;
    }
  };
  std::vector<std::size_t> order(anchors.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    if (priority(p) != priority(q)) return priority(p) < priority(q);
    return anchors[p].id < anchors[q].id;
  });
  std::vector<Rect> taken = reserved;
  std::vector<PlacedLabel> placed;
  for (const std::size_t i : order) {
    const Rect& b = boxes[i];
    const double w = widths[i], h = kLabelH, cx = b.x + b.w / 2, cy = b.y + b.h / 2;
    bool found = false;
    for (int pass = 0; pass < 2 && !found; ++pass) {
      for (std::size_t ring = 0; ring < std::size(kRings) && !found; ++ring) {
        const double d = kRings[ring];
        const double x0 = b.x, y0 = b.y, x1 = b.x + b.w, y1 = b.y + b.h;
        const double places[8][2] = {{x1 + d, y0 - d - h},     {x1 + d, cy - h / 2},     {cx - w / 2, y0 - d - h},
                                     {x0 - d - w, y0 - d - h}, {x0 - d - w, cy - h / 2}, {x0 - d - w, y1 + d},
                                     {cx - w / 2, y1 + d},     {x1 + d, y1 + d}};
        for (const auto& p : places) {
          const Rect r{std::round(p[0]), std::round(p[1]), w, h};
          if (r.x < 0 || r.y < 0 || r.x + r.w > width || r.y + r.h > height) continue;
          if (overlaps_any(r, taken)) continue;
          if (std::any_of(centres.begin(), centres.end(), [&](const Eigen::Vector2d& c) { return covers(r, c); }))
            continue;
          if (pass == 0 && overlaps_any(r, boxes)) continue;
          taken.push_back(r);
          placed.push_back({i, r, ring > 0});
          found = true;
          break;
        }
      }
    }
  }
  return placed;
}

void arrow(cairo_t* cr, double x0, double y0, double x1, double y1) {
  const double angle = std::atan2(y1 - y0, x1 - x0);
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x1, y1);
  cairo_stroke(cr);
  cairo_move_to(cr, x1, y1);
  cairo_line_to(cr, x1 - 8 * std::cos(angle - 0.4), y1 - 8 * std::sin(angle - 0.4));
  cairo_line_to(cr, x1 - 8 * std::cos(angle + 0.4), y1 - 8 * std::sin(angle + 0.4));
  cairo_close_path(cr);
  cairo_fill(cr);
}

// Map axes (bottom left) and a scale bar in metres (bottom right); returns
// the areas they take.
std::vector<Rect> draw_axes_and_scale(cairo_t* cr, int width, int height, double scale) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  cairo_set_source_rgb(cr, 0.13, 0.13, 0.13);
  cairo_set_line_width(cr, 1.5);
  const Rect axes{6, height - 66.0, 68, 60};
  const double ax = axes.x + 12, ay = axes.y + axes.h - 12;
  arrow(cr, ax, ay, ax + 40, ay);
  arrow(cr, ax, ay, ax, ay - 40);
  cairo_move_to(cr, ax + 44, ay + 4);
  cairo_show_text(cr, "x");
  cairo_move_to(cr, ax - 3, ay - 44);
  cairo_show_text(cr, "y");
  double metres = 0.01;
  for (const double step : {0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0}) {
    if (step <= 110 / scale) metres = step;
  }
  const double len = metres * scale;
  const double sx1 = width - 12, sx0 = sx1 - len, sy = height - 14;
  cairo_rectangle(cr, sx0 - 6, sy - 22, len + 12, 30);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.8);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 0.13, 0.13, 0.13);
  cairo_move_to(cr, sx0, sy - 5);
  cairo_line_to(cr, sx0, sy);
  cairo_line_to(cr, sx1, sy);
  cairo_line_to(cr, sx1, sy - 5);
  cairo_stroke(cr);
  char text[32];
  std::snprintf(text, sizeof text, "%g m", metres);
  cairo_text_extents_t e;
  cairo_text_extents(cr, text, &e);
  cairo_move_to(cr, (sx0 + sx1) / 2 - e.x_advance / 2, sy - 9);
  cairo_show_text(cr, text);
  return {axes, Rect{std::floor(sx0 - 6), sy - 22, std::ceil(len + 12), 30}};
}

}  // namespace

void ReplayOptions::validate() const {
  if (frame_stride < 1) throw pgm::OptionsError("ReplayOptions.frame_stride must be >= 1");
  if (!std::isfinite(context_range) || context_range < 0) {
    throw pgm::OptionsError("ReplayOptions.context_range must be finite and >= 0 (metres)");
  }
  if (!std::isnan(fov_length) && !(fov_length > 0)) {
    throw pgm::OptionsError("ReplayOptions.fov_length must be > 0 (metres) or NaN");
  }
  if (png_size < 64 || png_size > 8192) throw pgm::OptionsError("ReplayOptions.png_size must be in [64, 8192] pixels");
}

ReplayRecorder::ReplayRecorder(std::vector<std::string> categories, std::optional<CameraIntrinsics> camera,
                               ReplayOptions options)
    : categories_(std::move(categories)), camera_(camera.value_or(CameraIntrinsics{})), options_(std::move(options)) {
  options_.validate();
}

ReplayFrame ReplayRecorder::snapshot(std::int64_t frame_index, const Frame& frame, const WorldModel& world) const {
  ReplayFrame f;
  f.frame = frame_index;
  f.stamp = frame.stamp;
  f.detections = static_cast<int>(frame.detections.size());
  f.table = frame.table ? frame.table->polygon : last_table_;
  f.camera = frame.camera_pose.position.head<2>();
  // The wedge: rays through the left and right ends of the image's middle
  // row, at the wedge length along the optical axis, in the map's x-y plane.
  const double length = std::isnan(options_.fov_length) ? camera_.max_depth : options_.fov_length;
  for (int side = 0; side < 2; ++side) {
    const double u = side == 0 ? 0.0 : static_cast<double>(camera_.width);
    const Eigen::Vector3d ray((u - camera_.cx) / camera_.fx, 0.0, 1.0);
    f.fov_edges[static_cast<std::size_t>(side)] = frame.camera_pose.to_map(ray * length).head<2>();
  }
  std::vector<Eigen::Vector3d> positions;
  std::vector<bool> tracked;
  positions.reserve(static_cast<std::size_t>(world.size()));
  for (const Anchor& a : world.anchors()) {
    ReplayAnchor r;
    r.id = a.id;
    r.symbol = a.symbol;
    if (a.category >= 0 && a.category < static_cast<int>(categories_.size())) {
      r.label = categories_[static_cast<std::size_t>(a.category)];
    }
    r.probability = a.category_probability;
    r.tracked = a.tracked();
    if (const auto t = truth_of_anchor_.find(a.id); t != truth_of_anchor_.end()) {
      r.truth = t->second.category;
      r.artifact = t->second.artifact;
    }
    const auto corners = a.box.corners();
    // corners() lists the 8 corners; their x-y projections hold the 4 of the
    // footprint. Take them in angular order around the centre.
    std::vector<Eigen::Vector2d> xy;
    for (const auto& c : corners) {
      const Eigen::Vector2d p = c.head<2>();
      bool seen = false;
      for (const auto& q : xy) seen = seen || (q - p).norm() < 1e-9;
      if (!seen) xy.push_back(p);
    }
    const Eigen::Vector2d centre = a.box.center.head<2>();
    std::sort(xy.begin(), xy.end(), [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
      return std::atan2(p.y() - centre.y(), p.x() - centre.x()) < std::atan2(q.y() - centre.y(), q.x() - centre.x());
    });
    for (std::size_t i = 0; i < 4; ++i) r.corners[i] = xy.empty() ? centre : xy[std::min(i, xy.size() - 1)];
    r.in_view = in_triangle(centre, f.camera, f.fov_edges[0], f.fov_edges[1]);
    f.anchors.push_back(std::move(r));
    positions.push_back(a.position);
    tracked.push_back(a.tracked());
  }
  SceneGraphOptions sg;
  sg.context_range = options_.context_range;
  const SceneGraph graph = build_scene_graph(positions, tracked, sg);
  for (const auto& [u, v] : graph.edges) {
    const int a = graph.anchor_of_node[static_cast<std::size_t>(u)];
    const int b = graph.anchor_of_node[static_cast<std::size_t>(v)];
    f.edges.emplace_back(world[a].id, world[b].id);
  }
  return f;
}

void ReplayRecorder::add(std::int64_t frame_index, const Frame& frame, const FrameResult& result,
                         const WorldModel& world) {
  for (std::size_t i = 0; i < frame.detections.size() && i < result.anchor_of_detection.size(); ++i) {
    const Detection& d = frame.detections[i];
    const AnchorId a = result.anchor_of_detection[i];
    if (a < 0 || !d.truth) continue;
    Truth& t = truth_of_anchor_[a];
    t.artifact = d.truth->is_artifact();
    t.category = d.truth->category.value_or("");
  }
  for (const Event& e : result.events) {
    // A merged-away anchor's id is never reused; its truth is not needed.
    if (e.kind == EventKind::kDestroy || e.kind == EventKind::kMerge) truth_of_anchor_.erase(e.anchor);
  }
  events_since_recorded_.insert(events_since_recorded_.end(), result.events.begin(), result.events.end());
  ReplayFrame f = snapshot(frame_index, frame, world);
  if (frame.table) last_table_ = frame.table->polygon;
  pending_last_.reset();
  if (frame_index % options_.frame_stride == 0) {
    f.events = std::move(events_since_recorded_);
    events_since_recorded_.clear();
    frames_.push_back(std::move(f));
  } else {
    // Its events are those still pending when the frames are asked for.
    pending_last_ = std::move(f);
  }
}

void ReplayRecorder::add(std::int64_t frame_index, const Frame& frame, const WorldModel& world) {
  add(frame_index, frame, FrameResult{}, world);
}

void ReplayRecorder::add_events(const std::vector<Event>& events) {
  events_since_recorded_.insert(events_since_recorded_.end(), events.begin(), events.end());
}

std::vector<ReplayFrame> ReplayRecorder::frames() const {
  std::vector<ReplayFrame> out = frames_;
  if (pending_last_) {
    out.push_back(*pending_last_);
    out.back().events = events_since_recorded_;
  }
  return out;
}

nlohmann::json ReplayRecorder::to_json() const {
  nlohmann::json j;
  j["title"] = options_.title;
  j["categories"] = categories_;
  j["frames"] = nlohmann::json::array();
  for (const auto& f : frames_) j["frames"].push_back(frame_json(f, categories_));
  if (pending_last_) {
    ReplayFrame last = *pending_last_;
    last.events = events_since_recorded_;
    j["frames"].push_back(frame_json(last, categories_));
  }
  return j;
}

void ReplayRecorder::write_html(const std::filesystem::path& path) const {
  std::string data = to_json().dump();
  // Inside <script> the text must not contain "</"; JSON allows "<\/".
  std::string escaped;
  escaped.reserve(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (data[i] == '<' && i + 1 < data.size() && data[i + 1] == '/') {
      escaped += "<\\/";
      ++i;
    } else {
      escaped += data[i];
    }
  }
  std::string page = kPageHead;
  page += "<script type=\"application/json\" id=\"replay-data\">";
  page += escaped;
  page += "</script>";
  page += kPageTail;
  pgm::write_output_file(path, [&](std::ostream& out) { out << page; });
}

void ReplayRecorder::write_png(const std::filesystem::path& path) const {
  const auto all = frames();
  if (all.empty()) throw std::runtime_error(path.string() + ": no frames recorded for the replay image");
  write_replay_png(all.back(), path, options_.png_size);
}

void write_replay_png(const ReplayFrame& f, const std::filesystem::path& path, int size) {
  // The same view, colours and label placement as the page (kPageTail).
  double minx = 1e300, miny = 1e300, maxx = -1e300, maxy = -1e300;
  auto grow = [&](const Eigen::Vector2d& p) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return;
    minx = std::min(minx, p.x());
    maxx = std::max(maxx, p.x());
    miny = std::min(miny, p.y());
    maxy = std::max(maxy, p.y());
  };
  for (const auto& p : f.table) grow(p);
  for (const auto& a : f.anchors)
    for (const auto& c : a.corners) grow(c);
  if (minx > maxx) grow(f.camera);
  if (minx > maxx) minx = -1, miny = -1, maxx = 1, maxy = 1;
  const double margin = 0.25;
  minx -= margin, miny -= margin, maxx += margin, maxy += margin;
  const double w = maxx - minx, h = maxy - miny;
  const double scale = size / std::max(w, h);
  const int width = std::max(64, static_cast<int>(std::ceil(w * scale)));
  const int height = std::max(64, static_cast<int>(std::ceil(h * scale)));
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  cairo_t* cr = cairo_create(surface);
  auto X = [&](const Eigen::Vector2d& p) { return (p.x() - minx) * scale; };
  auto Y = [&](const Eigen::Vector2d& p) { return height - (p.y() - miny) * scale; };
  auto polygon = [&](const auto& points) {
    cairo_new_path(cr);
    bool first = true;
    for (const Eigen::Vector2d& p : points) {
      if (first)
        cairo_move_to(cr, X(p), Y(p));
      else
        cairo_line_to(cr, X(p), Y(p));
      first = false;
    }
    cairo_close_path(cr);
  };
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  if (!f.table.empty()) {
    polygon(f.table);
    cairo_set_source_rgb(cr, 0xe8 / 255.0, 0xdc / 255.0, 0xc0 / 255.0);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0x8c / 255.0, 0x7a / 255.0, 0x50 / 255.0);
    cairo_set_line_width(cr, 2);
    cairo_stroke(cr);
  }
  polygon(std::vector<Eigen::Vector2d>{f.camera, f.fov_edges[0], f.fov_edges[1]});
  cairo_set_source_rgba(cr, 1, 200 / 255.0, 0, 0.18);
  cairo_fill_preserve(cr);
  cairo_set_source_rgba(cr, 200 / 255.0, 150 / 255.0, 0, 0.8);
  cairo_set_line_width(cr, 1);
  cairo_stroke(cr);
  {
    const double cx = X(f.camera), cy = Y(f.camera);
    const bool outside = !(cx >= 0 && cx <= width && cy >= 0 && cy <= height);
    cairo_arc(cr, std::clamp(cx, 8.0, width - 8.0), std::clamp(cy, 8.0, height - 8.0), 5, 0, 2 * M_PI);
    cairo_set_source_rgb(cr, 0.75, 0.5, 0);
    if (outside) {
      cairo_set_line_width(cr, 2);
      cairo_stroke(cr);
    } else {
      cairo_fill(cr);
    }
  }
  std::unordered_map<AnchorId, Eigen::Vector2d> centre;
  for (const auto& a : f.anchors) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& p : a.corners) c += p / 4.0;
    centre[a.id] = c;
  }
  cairo_set_source_rgba(cr, 110 / 255.0, 110 / 255.0, 110 / 255.0, 0.45);
  cairo_set_line_width(cr, 1);
  for (const auto& [a, b] : f.edges) {
    const auto ia = centre.find(a), ib = centre.find(b);
    if (ia == centre.end() || ib == centre.end()) continue;
    cairo_move_to(cr, X(ia->second), Y(ia->second));
    cairo_line_to(cr, X(ib->second), Y(ib->second));
    cairo_stroke(cr);
  }
  int counts[3] = {0, 0, 0};  // correct, wrong, artifact
  std::vector<Rect> boxes;
  std::vector<Eigen::Vector2d> centres;  // of the boxes, in the image
  for (const auto& a : f.anchors) {
    const Verdict v = verdict(a);
    if (v == Verdict::kCorrect) ++counts[0];
    if (v == Verdict::kWrong) ++counts[1];
    if (v == Verdict::kArtifact) ++counts[2];
    const Colour& c = colour(v);
    const double alpha = a.in_view ? 1.0 : 0.6;
    polygon(a.corners);
    cairo_set_source_rgba(cr, c.r, c.g, c.b, c.fill_alpha * alpha);
    cairo_fill_preserve(cr);
    cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
    cairo_set_line_width(cr, 1.5);
    const double dash[] = {4.0, 3.0};
    cairo_set_dash(cr, dash, a.tracked ? 0 : 2, 0);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    Rect r{1e300, 1e300, -1e300, -1e300};
    for (const auto& p : a.corners) {
      r.x = std::min(r.x, X(p));
      r.y = std::min(r.y, Y(p));
      r.w = std::max(r.w, X(p));
      r.h = std::max(r.h, Y(p));
    }
    r.w -= r.x;
    r.h -= r.y;
    boxes.push_back(r);
    const Eigen::Vector2d& middle = centre.at(a.id);
    centres.emplace_back(X(middle), Y(middle));
  }
  std::vector<Rect> reserved = draw_axes_and_scale(cr, width, height, scale);
  reserved.push_back(Rect{0, 0, static_cast<double>(width), 24});  // the caption
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  std::vector<std::string> texts;
  std::vector<double> widths;
  for (const auto& a : f.anchors) {
    texts.push_back(label_text(a));
    cairo_text_extents_t e;
    cairo_text_extents(cr, texts.back().c_str(), &e);
    widths.push_back(std::ceil(e.x_advance) + 6);
  }
  const std::vector<PlacedLabel> labels = place_labels(f.anchors, boxes, centres, widths, reserved, width, height);
  for (const PlacedLabel& l : labels) {
    const Rect& r = l.rect;
    const Rect& b = boxes[l.anchor];
    if (l.leader) {
      const double px = std::clamp(r.x + r.w / 2, b.x, b.x + b.w), py = std::clamp(r.y + r.h / 2, b.y, b.y + b.h);
      cairo_move_to(cr, px, py);
      cairo_line_to(cr, std::clamp(px, r.x, r.x + r.w), std::clamp(py, r.y, r.y + r.h));
      cairo_set_source_rgba(cr, 40 / 255.0, 40 / 255.0, 40 / 255.0, 0.7);
      cairo_set_line_width(cr, 1);
      cairo_stroke(cr);
    }
    cairo_rectangle(cr, r.x, r.y, r.w, r.h);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
    cairo_fill(cr);
    const Colour& c = colour(verdict(f.anchors[l.anchor]));
    cairo_rectangle(cr, r.x + 0.5, r.y + 0.5, r.w - 1, r.h - 1);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.07, 0.07, 0.07);
    cairo_move_to(cr, r.x + 3, r.y + 11.5);
    cairo_show_text(cr, texts[l.anchor].c_str());
  }
  const bool has_truth = std::any_of(f.anchors.begin(), f.anchors.end(),
                                     [](const ReplayAnchor& a) { return !a.truth.empty() || a.artifact; });
  char caption[256];
  std::snprintf(caption, sizeof caption, "frame %lld, t = %.1f s, %zu anchors, %zu context edges",
                static_cast<long long>(f.frame), f.stamp, f.anchors.size(), f.edges.size());
  std::string text = caption;
  if (has_truth) {
    std::snprintf(caption, sizeof caption, "; labels %d correct, %d wrong, %d artifacts", counts[0], counts[1],
                  counts[2]);
    text += caption;
  }
  if (const std::size_t hidden = f.anchors.size() - labels.size(); hidden > 0)
    text += "; " + std::to_string(hidden) + (hidden == 1 ? " label" : " labels") + " without room";
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_move_to(cr, 8, 18);
  cairo_show_text(cr, text.c_str());
  write_png_atomically(surface, cr, path);
}

}  // namespace anchoring
