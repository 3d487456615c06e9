#include "evidence/pictures.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "base/base64.h"
#include "exploration/report.h"
#include "geometry/polytope.h"
#include "modeler/render.h"

namespace aex::evidence {

namespace {

using namespace aex::blackboard;
using geometry::Vec3;
using nlohmann::json;

const ObservationInfo* FirstObservation(const State& s, const std::string& kind) {
  for (size_t id = 1; id <= s.observation_count(); ++id) {
    const ObservationInfo* o = s.observation(static_cast<ObservationId>(id));
    if (o != nullptr && o->kind == kind) return o;
  }
  return nullptr;
}

Status WriteMat(const cv::Mat& image, const std::string& path) {
  if (!cv::imwrite(path, image)) return IoError(path + ": cannot write the picture");
  return Status::Ok();
}

// A grey picture (row by row from the top) as an OpenCV image.
cv::Mat Grey(const std::vector<uint8_t>& pixels, int width, int height) {
  return cv::Mat(height, width, CV_8UC1, const_cast<uint8_t*>(pixels.data())).clone();
}

// A caption under a tile: the tile grows by a strip of white with the text in it.
cv::Mat Captioned(const cv::Mat& tile, const std::string& text) {
  cv::Mat out(tile.rows + 22, tile.cols, CV_8UC1, cv::Scalar(255));
  tile.copyTo(out(cv::Rect(0, 0, tile.cols, tile.rows)));
  cv::putText(out, text, cv::Point(4, tile.rows + 16), cv::FONT_HERSHEY_SIMPLEX, 0.42,
              cv::Scalar(0), 1, cv::LINE_AA);
  return out;
}

// Tiles of equal size in rows of `per_row`, the last row filled with white.
cv::Mat Grid(const std::vector<cv::Mat>& tiles, int per_row) {
  if (tiles.empty()) return cv::Mat(10, 10, CV_8UC1, cv::Scalar(255));
  const int w = tiles[0].cols, h = tiles[0].rows;
  const int cols = std::min<int>(per_row, static_cast<int>(tiles.size()));
  const int rows = (static_cast<int>(tiles.size()) + per_row - 1) / per_row;
  cv::Mat out(rows * h, cols * w, CV_8UC1, cv::Scalar(255));
  for (size_t i = 0; i < tiles.size(); ++i) {
    const int r = static_cast<int>(i) / per_row, c = static_cast<int>(i) % per_row;
    tiles[i].copyTo(out(cv::Rect(c * w, r * h, w, h)));
  }
  return out;
}

// A box as a solid; a flat one (the camera's 2-D box) 1 mm high so that it shows.
geometry::Polyhedron BoxSolid(geometry::Box3 box) {
  if (box.Size().z() < 0.001) box.Extend(Vec3(box.min().x(), box.min().y(), box.min().z() + 0.001));
  const geometry::ConvexPolytope c = geometry::ConvexPolytope::FromBox(box);
  geometry::Polyhedron p;
  p.vertices = c.vertices();
  for (const geometry::ConvexPolytope::Face& f : c.faces()) {
    if (f.loop.empty()) continue;
    p.faces.push_back({static_cast<int>(p.planes.size()), f.loop, false});
    p.planes.push_back(f.plane);
  }
  return p;
}

// The version of an object's descriptor that was current right after action `a`: the latest one
// posted by an action no later than it.
const Descriptor* AsOf(const State& s, EntityId object, const std::string& name, ActionId a) {
  const Descriptor* best = nullptr;
  for (const Descriptor* d : s.History(object, name)) {
    if (d->provenance.action <= a && (best == nullptr || d->seq > best->seq)) best = d;
  }
  return best;
}

}  // namespace

Status WriteObservationImage(const State& s, const Store& store, const std::string& kind,
                             const std::string& path) {
  const ObservationInfo* info = FirstObservation(s, kind);
  if (info == nullptr) return NotFound("the blackboard holds no observation of kind " + kind);
  Result<Observation> o = store.ReadObservation(info->id);
  if (!o.ok()) return o.status();
  const cv::Mat image = cv::imdecode(o->data, cv::IMREAD_UNCHANGED);
  if (image.empty()) return Corrupt("observation " + std::to_string(info->id) + " is no image");
  return WriteMat(image, path);
}

Status WriteScansPlot(const State& s, const Store& store, const std::string& path) {
  // The two coarse scans (x and y) of the first object scanned.
  ActionId action = 0;
  std::vector<const ObservationInfo*> scans;
  for (size_t id = 1; id <= s.observation_count(); ++id) {
    const ObservationInfo* o = s.observation(static_cast<ObservationId>(id));
    if (o == nullptr || o->kind != "range_scans") continue;
    if (action == 0) action = o->action;
    if (o->action == action) scans.push_back(o);
  }
  if (scans.empty()) return NotFound("the blackboard holds no coarse range scans");
  std::string data[2];
  std::string label[2];
  for (size_t k = 0; k < scans.size() && k < 2; ++k) {
    Result<Observation> o = store.ReadObservation(scans[k]->id);
    if (!o.ok()) return o.status();
    const json meta = json::parse(scans[k]->meta_json, nullptr, false);
    const json points = json::parse(o->data.begin(), o->data.end(), nullptr, false);
    if (!meta.is_object() || !points.is_array())
      return Corrupt("observation " + std::to_string(scans[k]->id) + " is no range scan");
    const bool along_x = meta.value("direction", "x") == "x";
    const int per_line = std::max(1, meta.value("samples_per_line", 1));
    label[k] = along_x ? "x" : "y";
    // A block of readings per line (blank lines between): position along the line, height.
    for (size_t i = 0; i < points.size(); ++i) {
      if (i > 0 && i % per_line == 0) data[k] += "\n\n";
      const json& p = points[i];
      if (!p.is_array()) continue;
      char line[64];
      std::snprintf(line, sizeof line, "%.2f %.3f\n", 1000 * p[along_x ? 0 : 1].get<double>(),
                    1000 * p[2].get<double>());
      data[k] += line;
    }
  }
  std::string script = "set terminal pngcairo size 960,360 font 'sans,10'\nset output '" + path +
                       "'\nset multiplot layout 1,2\nset ylabel 'height (mm)'\nunset key\n";
  for (int k = 0; k < 2 && !data[k].empty(); ++k) {
    script += "set title 'coarse scan along " + label[k] + "'\nset xlabel '" + label[k] +
              " (mm)'\nplot '-' with lines lw 1\n" + data[k] + "\ne\n";
  }
  script += "unset multiplot\n";
  return Gnuplot(script);
}

Result<std::vector<std::string>> WriteStepsPicture(const State& s, const geometry::Box3& workspace,
                                                   const std::string& path) {
  const std::vector<EntityId> objects = s.EntitiesOfKind(EntityKind::kObject);
  // The actions after which an object's box or model changed.
  std::set<ActionId> changed;
  for (EntityId o : objects) {
    for (const char* name : {"object.bbox", "object.model"}) {
      for (const Descriptor* d : s.History(o, name)) changed.insert(d->provenance.action);
    }
  }
  std::vector<ActionId> frames(changed.begin(), changed.end());
  if (frames.size() > 16) {  // every step would be too many: evenly spaced ones and the last
    std::vector<ActionId> kept;
    for (size_t i = 0; i < 16; ++i) kept.push_back(frames[i * (frames.size() - 1) / 15]);
    frames = kept;
  }
  modeler::View view;
  view.width = 320;
  view.height = 240;
  view.azimuth_deg = -60;
  view.elevation_deg = 35;
  // Framed on what the exploration found, in every step (each object's boxes and models), with a
  // margin; the table's top at the bottom.
  geometry::Box3 frame;
  for (EntityId o : objects) {
    for (const Descriptor* d : s.History(o, "object.bbox")) {
      const geometry::Box3& b = std::get<geometry::Box3>(d->value);
      frame.Extend(b.min());
      frame.Extend(b.max());
    }
  }
  if (frame.empty()) frame = workspace;
  const Vec3 margin = 0.1 * frame.Size() + Vec3(0.005, 0.005, 0.005);
  frame = geometry::Box3(frame.min() - margin, frame.max() + margin);
  std::vector<cv::Mat> tiles;
  std::vector<std::string> captions;
  ActionId sensed = 0;  // the last sensing action up to a frame
  for (ActionId a : frames) {
    std::vector<geometry::Polyhedron> solids;
    for (EntityId o : objects) {
      const Descriptor* model = AsOf(s, o, "object.model", a);
      const Descriptor* category = AsOf(s, o, "object.category", a);
      const bool thin = category != nullptr && std::get<std::string>(category->value) == "thin";
      if (model != nullptr && !thin) {
        Result<geometry::Polyhedron> p =
            exploration::ModelPolyhedron(std::get<JsonText>(model->value).text);
        if (p.ok()) {
          solids.push_back(std::move(*p));
          continue;
        }
      }
      if (const Descriptor* box = AsOf(s, o, "object.bbox", a))
        solids.push_back(BoxSolid(std::get<geometry::Box3>(box->value)));
    }
    for (ActionId b = sensed + 1; b <= a; ++b) {
      if (s.action(b) != nullptr && s.action(b)->sensor != "none") sensed = b;
    }
    const Action* action = s.action(a);
    const Action* last = s.action(sensed);
    std::string caption = std::to_string(captions.size() + 1) + ". ";
    if (action != nullptr && action->sensor == "none" && last != nullptr)
      caption += "model after " + last->knowledge_source;
    else if (action != nullptr)
      caption += action->knowledge_source;
    captions.push_back(caption);
    tiles.push_back(Captioned(
        Grey(modeler::RenderGrey(solids, frame, view), view.width, view.height), caption));
  }
  AEX_RETURN_IF_ERROR(WriteMat(Grid(tiles, 4), path));
  return captions;
}

Status WriteImprint(const std::string& png_base64, const std::string& path) {
  const std::vector<uint8_t> bytes = DecodeBase64(png_base64);
  const cv::Mat image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (image.empty()) return Corrupt("the imprint is no PNG picture");
  // A pixel a cell: shown eight times as large, each cell a square.
  cv::Mat large;
  cv::resize(image, large, cv::Size(), 8, 8, cv::INTER_NEAREST);
  return WriteMat(large, path);
}

Status WriteSheet(const std::vector<Pair>& pairs, const std::string& path) {
  modeler::View view;
  view.width = 200;
  view.height = 160;
  std::vector<cv::Mat> tiles;
  for (const Pair& p : pairs) {
    // Both framed on the left one (the truth), so that sizes compare.
    const geometry::Box3 frame = p.left.Bounds();
    cv::Mat both;
    cv::hconcat(Grey(modeler::RenderGrey({p.left}, frame, view), view.width, view.height),
                Grey(modeler::RenderGrey({p.right}, frame, view), view.width, view.height), both);
    cv::line(both, cv::Point(view.width, 0), cv::Point(view.width, view.height), cv::Scalar(180));
    tiles.push_back(Captioned(both, p.caption));
  }
  return WriteMat(Grid(tiles, 3), path);
}

Status Gnuplot(const std::string& script) {
  FILE* pipe = ::popen("gnuplot 2>&1", "w");
  if (pipe == nullptr) return Unavailable("cannot start gnuplot: run scripts/setup.sh");
  std::fwrite(script.data(), 1, script.size(), pipe);
  const int status = ::pclose(pipe);
  if (status != 0) {
    return Unavailable("gnuplot failed (exit status " + std::to_string(status) +
                       "); is it installed? scripts/setup.sh installs gnuplot-nox");
  }
  return Status::Ok();
}

}  // namespace aex::evidence
