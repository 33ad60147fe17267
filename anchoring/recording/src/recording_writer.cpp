#include "anchoring/recording_writer.hpp"

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "anchoring/point_cloud_io.hpp"
#include "anchoring/recording_reader.hpp"

namespace anchoring {

using nlohmann::json;

namespace {

json to_json(const features::OrientedBox& b) {
  return json{{"center", {b.center.x(), b.center.y(), b.center.z()}},
              {"size", {b.size.x(), b.size.y(), b.size.z()}},
              {"yaw", b.yaw}};
}

json to_json(const CameraIntrinsics& k) {
  return json{
      {"width", k.width},         {"height", k.height},      {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy},
      {"min_depth", k.min_depth}, {"max_depth", k.max_depth}};
}

std::string frame_cloud_name(std::int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "clouds/%06lld.pcd", static_cast<long long>(index));
  return buf;
}

}  // namespace

RecordingWriter::RecordingWriter(std::filesystem::path directory, RecordingHeader header)
    : directory_(std::move(directory)), header_(std::move(header)) {
  if (header_.categories.empty()) throw RecordingWriteError("recording header: no categories");
  if (const std::string problem = scene_name_problem(header_.scene); !problem.empty()) {
    throw RecordingWriteError("recording header: " + problem);
  }
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) throw RecordingWriteError("cannot create directory '" + directory_.string() + "': " + ec.message());
  final_path_ = directory_ / "recording.jsonl";
  pgm::remove_stale_temporaries(directory_);
  pgm::remove_stale_temporaries(directory_ / "clouds");
  try {
    out_ = std::make_unique<pgm::OutputFile>(final_path_);
  } catch (const pgm::OutputError& e) {
    throw RecordingWriteError(e.what());
  }
  json h{{"type", "header"},
         {"format", "anchoring-recording"},
         {"version", kRecordingFormatVersion},
         {"scene", header_.scene},
         {"categories", header_.categories}};
  if (header_.camera) h["camera"] = to_json(*header_.camera);
  const std::string text = h.dump();
  out_->stream() << text << '\n';
  json_bytes_ += text.size() + 1;
}

RecordingWriter::~RecordingWriter() = default;  // an uncommitted OutputFile removes its temporary

void RecordingWriter::write_line(const std::string& text, double stamp, bool is_frame) {
  if (closed_) throw RecordingWriteError("write after close: " + final_path_.string());
  if (!std::isfinite(stamp)) throw RecordingWriteError("non-finite stamp");
  if (last_stamp_ && stamp < *last_stamp_) throw RecordingWriteError("stamps out of time order");
  if (is_frame && last_frame_stamp_ && !(stamp > *last_frame_stamp_)) {
    throw RecordingWriteError("frame stamps must increase strictly");
  }
  out_->stream() << text << '\n';
  if (!out_->stream()) throw RecordingWriteError("write error on '" + final_path_.string() + "'");
  json_bytes_ += text.size() + 1;
  last_stamp_ = stamp;
  if (is_frame) last_frame_stamp_ = stamp;
}

void RecordingWriter::write(const Frame& frame, const features::OrganizedCloud* cloud) {
  const auto& q = frame.camera_pose.orientation;
  const auto& p = frame.camera_pose.position;
  json j{{"type", "frame"},
         {"stamp", frame.stamp},
         {"camera_pose", {{"position", {p.x(), p.y(), p.z()}}, {"orientation", {q.x(), q.y(), q.z(), q.w()}}}}};
  if (frame.table) {
    json poly = json::array();
    for (const auto& v : frame.table->polygon) poly.push_back({v.x(), v.y()});
    j["table"] = {{"polygon", std::move(poly)}, {"height", frame.table->height}};
  }
  std::optional<std::string> cloud_path = frame.cloud;
  if (cloud) {
    if (!header_.camera) throw RecordingWriteError("a cloud needs a camera in the recording header");
    if (!cloud_path) cloud_path = frame_cloud_name(frames_);
    const auto path = directory_ / *cloud_path;
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    try {
      write_point_cloud(path, *cloud, *header_.camera);
    } catch (const PointCloudError& e) {
      throw RecordingWriteError(e.what());
    }
    cloud_bytes_ += std::filesystem::file_size(path, ec);
    ++clouds_;
  }
  if (cloud_path) j["cloud"] = *cloud_path;
  json dets = json::array();
  for (const auto& d : frame.detections) {
    if (d.confidences.size() != header_.categories.size()) {
      throw RecordingWriteError("a detection's confidence vector has " + std::to_string(d.confidences.size()) +
                                " values, expected " + std::to_string(header_.categories.size()));
    }
    json dj = json::object();
    if (d.track_id) dj["track_id"] = *d.track_id;
    dj["box"] = to_json(d.box);
    dj["confidences"] = d.confidences;
    if (d.truth) {
      json t{{"object", nullptr}};
      if (d.truth->object) t["object"] = *d.truth->object;
      if (d.truth->category) t["category"] = *d.truth->category;
      dj["truth"] = std::move(t);
    }
    dets.push_back(std::move(dj));
  }
  j["detections"] = std::move(dets);
  write_line(j.dump(), frame.stamp, true);
  ++frames_;
}

void RecordingWriter::write(const FluentLine& f) {
  json j{{"type", "fluent"}, {"stamp", f.stamp}, {"name", f.name}, {"category", f.category}, {"box", to_json(f.box)}};
  write_line(j.dump(), f.stamp, false);
}

void RecordingWriter::write(const TruthLine& t) {
  json j{{"type", "truth"}, {"stamp", t.stamp}, {"removed", t.removed}};
  write_line(j.dump(), t.stamp, false);
}

void RecordingWriter::write(const RecordingItem& item, const features::OrganizedCloud* cloud) {
  if (const auto* f = std::get_if<Frame>(&item)) {
    write(*f, cloud);
  } else if (const auto* fl = std::get_if<FluentLine>(&item)) {
    write(*fl);
  } else {
    write(std::get<TruthLine>(item));
  }
}

void RecordingWriter::close() {
  if (closed_) return;
  try {
    out_->commit();
  } catch (const pgm::OutputError& e) {
    out_.reset();
    closed_ = true;
    throw RecordingWriteError(e.what());
  }
  out_.reset();
  closed_ = true;
}

std::uintmax_t RecordingWriter::bytes_written() const { return json_bytes_ + cloud_bytes_; }

}  // namespace anchoring
