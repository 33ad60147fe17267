#include "anchoring/replay.hpp"

#include "anchoring/png_file.hpp"

#include <algorithm>
#include <cmath>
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
body { font-family: sans-serif; margin: 12px; background: #fafafa; color: #222; }
#view { border: 1px solid #999; background: #fff; }
#controls { margin: 8px 0; display: flex; gap: 10px; align-items: center; }
#slider { width: 480px; }
.legend span { display: inline-block; margin-right: 14px; }
.swatch { display: inline-block; width: 14px; height: 10px; margin-right: 4px; vertical-align: middle; }
#errors { color: #b00; }
#drawn { display: none; }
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
  <button id="play" type="button">Play</button>
  <input id="slider" type="range" min="0" max="0" value="0">
  <span id="info"></span>
</div>
<canvas id="view" width="900" height="640"></canvas>
<div class="legend">
  <span><i class="swatch" style="background:#1f77b4"></i>tracked anchor</span>
  <span><i class="swatch" style="background:#aaaaaa"></i>untracked anchor</span>
  <span><i class="swatch" style="background:#d62728"></i>context edge (scene graph)</span>
  <span><i class="swatch" style="background:rgba(255,200,0,0.5)"></i>camera field of view</span>
  <span><i class="swatch" style="background:#e8dcc0"></i>table</span>
</div>
<pre id="errors"></pre>
<div id="drawn" data-frame=""></div>
)HTML";

constexpr const char* kPageTail = R"HTML(
<script>
(function () {
  var data = JSON.parse(document.getElementById('replay-data').textContent);
  var frames = data.frames;
  document.getElementById('title').textContent = data.title;
  document.title = data.title;
  var canvas = document.getElementById('view');
  var ctx = canvas.getContext('2d');
  var slider = document.getElementById('slider');
  var info = document.getElementById('info');
  var drawn = document.getElementById('drawn');
  slider.max = Math.max(0, frames.length - 1);

  // One view for all frames: the bounds of every table, anchor and camera.
  var minx = Infinity, miny = Infinity, maxx = -Infinity, maxy = -Infinity;
  function grow(p) {
    minx = Math.min(minx, p[0]); maxx = Math.max(maxx, p[0]);
    miny = Math.min(miny, p[1]); maxy = Math.max(maxy, p[1]);
  }
  frames.forEach(function (f) {
    f.table.forEach(grow);
    f.anchors.forEach(function (a) { a.corners.forEach(grow); });
    grow(f.camera);
  });
  if (!isFinite(minx)) { minx = -1; miny = -1; maxx = 1; maxy = 1; }
  var margin = 0.3;
  minx -= margin; miny -= margin; maxx += margin; maxy += margin;
  var scale = Math.min(canvas.width / (maxx - minx), canvas.height / (maxy - miny));
  function X(p) { return (p[0] - minx) * scale; }
  function Y(p) { return canvas.height - (p[1] - miny) * scale; }  // map y up

  function polygon(points) {
    ctx.beginPath();
    points.forEach(function (p, i) { if (i === 0) ctx.moveTo(X(p), Y(p)); else ctx.lineTo(X(p), Y(p)); });
    ctx.closePath();
  }
  function centre(a) {
    var x = 0, y = 0;
    a.corners.forEach(function (p) { x += p[0]; y += p[1]; });
    return [x / 4, y / 4];
  }

  function draw(index) {
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (frames.length === 0) { info.textContent = 'no frames'; return; }
    var f = frames[index];
    if (f.table.length > 0) {
      polygon(f.table);
      ctx.fillStyle = '#e8dcc0'; ctx.fill();
      ctx.strokeStyle = '#8c7a50'; ctx.lineWidth = 2; ctx.stroke();
    }
    // Field of view: a wedge from the camera.
    polygon([f.camera, f.fov[0], f.fov[1]]);
    ctx.fillStyle = 'rgba(255,200,0,0.18)'; ctx.fill();
    ctx.strokeStyle = 'rgba(200,150,0,0.8)'; ctx.lineWidth = 1; ctx.stroke();
    ctx.beginPath(); ctx.arc(X(f.camera), Y(f.camera), 5, 0, 2 * Math.PI);
    ctx.fillStyle = '#c08000'; ctx.fill();
    var byId = {};
    f.anchors.forEach(function (a) { byId[a.id] = a; });
    ctx.strokeStyle = '#d62728'; ctx.lineWidth = 1.5;
    f.edges.forEach(function (e) {
      var a = byId[e[0]], b = byId[e[1]];
      if (!a || !b) return;
      var p = centre(a), q = centre(b);
      ctx.beginPath(); ctx.moveTo(X(p), Y(p)); ctx.lineTo(X(q), Y(q)); ctx.stroke();
    });
    var ids = [];
    ctx.font = '12px sans-serif';
    f.anchors.forEach(function (a) {
      polygon(a.corners);
      ctx.fillStyle = a.tracked ? 'rgba(31,119,180,0.55)' : 'rgba(170,170,170,0.55)';
      ctx.fill();
      ctx.strokeStyle = a.tracked ? '#1f77b4' : '#777777'; ctx.lineWidth = 1.5; ctx.stroke();
      var c = centre(a);
      ctx.fillStyle = '#111';
      var text = a.symbol + (a.label ? ': ' + a.label : '');
      ctx.fillText(text, X(c) + 6, Y(c) - 6);
      ids.push(a.id);
    });
    drawn.setAttribute('data-frame', String(f.frame));
    drawn.textContent = ids.join(' ');
    var tracked = f.anchors.filter(function (a) { return a.tracked; }).length;
    info.textContent = 'frame ' + f.frame + ' (t = ' + f.stamp.toFixed(1) + ' s): ' + f.anchors.length +
        ' anchors, ' + tracked + ' tracked, ' + f.edges.length + ' context edges, ' + f.detections + ' detections';
  }

  // #frame=N selects the recorded frame whose frame number is N (or the
  // nearest earlier one).
  function indexOfFrame(n) {
    var best = 0;
    for (var i = 0; i < frames.length; ++i) if (frames[i].frame <= n) best = i;
    return best;
  }
  var start = 0;
  var m = /frame=(\d+)/.exec(window.location.hash);
  if (m) start = indexOfFrame(parseInt(m[1], 10));
  slider.value = start;
  draw(start);
  slider.addEventListener('input', function () { draw(parseInt(slider.value, 10)); });
  var timer = null;
  var play = document.getElementById('play');
  play.addEventListener('click', function () {
    if (timer) { clearInterval(timer); timer = null; play.textContent = 'Play'; return; }
    play.textContent = 'Pause';
    timer = setInterval(function () {
      var i = parseInt(slider.value, 10) + 1;
      if (i >= frames.length) i = 0;
      slider.value = i;
      draw(i);
    }, 100);
  });
})();
</script>
</body>
</html>
)HTML";

nlohmann::json point(const Eigen::Vector2d& p) {
  // Millimetre precision keeps the page small.
  return nlohmann::json::array({std::round(p.x() * 1000.0) / 1000.0, std::round(p.y() * 1000.0) / 1000.0});
}

nlohmann::json frame_json(const ReplayFrame& f) {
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
    ja["p"] = std::round(a.probability * 1000.0) / 1000.0;
    ja["tracked"] = a.tracked;
    ja["corners"] = nlohmann::json::array();
    for (const auto& c : a.corners) ja["corners"].push_back(point(c));
    j["anchors"].push_back(std::move(ja));
  }
  j["edges"] = nlohmann::json::array();
  for (const auto& [a, b] : f.edges) j["edges"].push_back(nlohmann::json::array({a, b}));
  return j;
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

void ReplayRecorder::add(std::int64_t frame_index, const Frame& frame, const WorldModel& world) {
  ReplayFrame f = snapshot(frame_index, frame, world);
  if (frame.table) last_table_ = frame.table->polygon;
  pending_last_.reset();
  if (frame_index % options_.frame_stride == 0) {
    frames_.push_back(std::move(f));
  } else {
    pending_last_ = std::move(f);
  }
}

std::vector<ReplayFrame> ReplayRecorder::frames() const {
  std::vector<ReplayFrame> out = frames_;
  if (pending_last_) out.push_back(*pending_last_);
  return out;
}

nlohmann::json ReplayRecorder::to_json() const {
  nlohmann::json j;
  j["title"] = options_.title;
  j["categories"] = categories_;
  j["frames"] = nlohmann::json::array();
  for (const auto& f : frames_) j["frames"].push_back(frame_json(f));
  if (pending_last_) j["frames"].push_back(frame_json(*pending_last_));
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
  double minx = 1e300, miny = 1e300, maxx = -1e300, maxy = -1e300;
  auto grow = [&](const Eigen::Vector2d& p) {
    minx = std::min(minx, p.x());
    maxx = std::max(maxx, p.x());
    miny = std::min(miny, p.y());
    maxy = std::max(maxy, p.y());
  };
  for (const auto& p : f.table) grow(p);
  for (const auto& a : f.anchors)
    for (const auto& c : a.corners) grow(c);
  grow(f.camera);
  const double margin = 0.3;
  minx -= margin, miny -= margin, maxx += margin, maxy += margin;
  const double w = maxx - minx, h = maxy - miny;
  const double scale = size / std::max(w, h);
  const int width = std::max(1, static_cast<int>(std::ceil(w * scale)));
  const int height = std::max(1, static_cast<int>(std::ceil(h * scale)));
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  cairo_t* cr = cairo_create(surface);
  auto X = [&](const Eigen::Vector2d& p) { return (p.x() - minx) * scale; };
  auto Y = [&](const Eigen::Vector2d& p) { return height - (p.y() - miny) * scale; };
  auto polygon = [&](const auto& points) {
    cairo_new_path(cr);
    bool first = true;
    for (const Eigen::Vector2d& p : points) {
      if (first) cairo_move_to(cr, X(p), Y(p));
      else cairo_line_to(cr, X(p), Y(p));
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
  cairo_arc(cr, X(f.camera), Y(f.camera), 5, 0, 2 * M_PI);
  cairo_set_source_rgb(cr, 0.75, 0.5, 0);
  cairo_fill(cr);
  std::unordered_map<AnchorId, Eigen::Vector2d> centre;
  for (const auto& a : f.anchors) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& p : a.corners) c += p / 4.0;
    centre[a.id] = c;
  }
  cairo_set_source_rgb(cr, 0xd6 / 255.0, 0x27 / 255.0, 0x28 / 255.0);
  cairo_set_line_width(cr, 1.5);
  for (const auto& [a, b] : f.edges) {
    const auto ia = centre.find(a), ib = centre.find(b);
    if (ia == centre.end() || ib == centre.end()) continue;
    cairo_move_to(cr, X(ia->second), Y(ia->second));
    cairo_line_to(cr, X(ib->second), Y(ib->second));
    cairo_stroke(cr);
  }
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  for (const auto& a : f.anchors) {
    polygon(a.corners);
    if (a.tracked) cairo_set_source_rgba(cr, 31 / 255.0, 119 / 255.0, 180 / 255.0, 0.55);
    else cairo_set_source_rgba(cr, 170 / 255.0, 170 / 255.0, 170 / 255.0, 0.55);
    cairo_fill_preserve(cr);
    if (a.tracked) cairo_set_source_rgb(cr, 31 / 255.0, 119 / 255.0, 180 / 255.0);
    else cairo_set_source_rgb(cr, 0.47, 0.47, 0.47);
    cairo_set_line_width(cr, 1.5);
    cairo_stroke(cr);
    const Eigen::Vector2d& c = centre[a.id];
    cairo_set_source_rgb(cr, 0.07, 0.07, 0.07);
    cairo_move_to(cr, X(c) + 6, Y(c) - 6);
    const std::string text = a.symbol + (a.label.empty() ? "" : ": " + a.label);
    cairo_show_text(cr, text.c_str());
  }
  char caption[160];
  std::snprintf(caption, sizeof caption, "frame %lld, t = %.1f s, %zu anchors, %zu context edges",
                static_cast<long long>(f.frame), f.stamp, f.anchors.size(), f.edges.size());
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_move_to(cr, 8, 18);
  cairo_show_text(cr, caption);
  write_png_atomically(surface, cr, path);
}

}  // namespace anchoring
