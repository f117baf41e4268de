// trajrt plot --model M.trajrt --data FILE --t T -o scene.svg [--derivative central|causal]
// One scene timestep as an SVG: the scene's map layers (JSON scenes with a map),
// every predicted agent's history, ground-truth future, its latent modes
// (opacity by p(z|x)), the most likely path; vehicles as boxes along their
// heading, pedestrians as dots, the ego robot and its plan in purple; a scale bar.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "arg_parser.h"
#include "commands.h"
#include "scene_file.h"
#include "trajrt/predictor.h"
#include "trajrt/scene_inputs.h"

namespace trajrt::cli {
namespace {

void print_help(std::ostream& os) {
  os << "usage: trajrt plot --model M.trajrt --data FILE --t T -o OUT.svg [--derivative central|causal]\n"
        "\n"
        "Draws scene timestep T of a JSON scene (docs/scene_format.md) or a raw ETH/UCY\n"
        "file: the scene's map layers (each a translucent colour, pixels >= 128 drawn),\n"
        "for every agent predicted at T its history (grey), ground-truth future (green,\n"
        "dashed, where the scene has it), the latent modes (blue, opacity by p(z|x)) and\n"
        "the most likely path (red); agents whose type has a heading (vehicles) as\n"
        "4.5 m x 1.9 m boxes, others as dots; the ego robot and its plan in purple,\n"
        "other agents the model does not predict in light grey; plus a scale bar.\n"
        "The SVG needs nothing but a browser.\n"
        "\n"
        "  --model M          the converted model\n"
        "  --data FILE        FILE.json scene, or raw ETH/UCY tracker file\n"
        "  --t T              scene timestep to draw\n"
        "  -o, --output F     the SVG to write\n"
        "  --derivative D     raw ETH/UCY files only: central (default) or causal\n"
        "  --help             show this help\n";
}

using Point = std::pair<double, double>;
using Path = std::vector<Point>;

struct Bounds {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  void add(double x, double y) {
    x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  }
};

class Svg {
 public:
  Svg(const Bounds& b, double width_px) : b_(b) {
    const double w = std::max(b.x1 - b.x0, 1.0), h = std::max(b.y1 - b.y0, 1.0);
    scale_ = width_px / w;
    width_ = width_px;
    height_ = h * scale_;
  }
  double X(double x) const { return (x - b_.x0) * scale_ + margin_; }
  double Y(double y) const { return (b_.y1 - y) * scale_ + margin_; }  // world y points up
  void polyline(const Path& pts, const char* color, double width, double opacity, const char* dash = nullptr) {
    if (pts.size() < 2) return;
    os_ << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"" << width << "\" stroke-opacity=\""
        << opacity << "\" stroke-linejoin=\"round\"" << (dash ? std::string(" stroke-dasharray=\"") + dash + "\"" : "")
        << " points=\"";
    for (auto [x, y] : pts) os_ << X(x) << "," << Y(y) << " ";
    os_ << "\"/>\n";
  }
  void circle(double x, double y, double r, const char* color) {
    os_ << "<circle cx=\"" << X(x) << "\" cy=\"" << Y(y) << "\" r=\"" << r << "\" fill=\"" << color << "\"/>\n";
  }
  void polygon(const Path& pts, const char* fill, const char* stroke) {
    os_ << "<polygon fill=\"" << fill << "\" stroke=\"" << stroke << "\" stroke-width=\"1.5\" points=\"";
    for (auto [x, y] : pts) os_ << X(x) << "," << Y(y) << " ";
    os_ << "\"/>\n";
  }
  void text(double px, double py, const std::string& s, int size = 12, const char* color = nullptr) {
    os_ << "<text x=\"" << px << "\" y=\"" << py << "\" font-family=\"sans-serif\" font-size=\"" << size << "\""
        << (color ? std::string(" fill=\"") + color + "\"" : "") << ">" << s << "</text>\n";
  }
  void raw(const std::string& s) { os_ << s; }
  // Room for `lines` legend lines below the plot (the first is the scale bar's).
  void set_legend_lines(int lines) { legend_height_ = 30 + 18 * (lines - 1); }
  std::string str() const {
    std::ostringstream out;
    const double w = width_ + 2 * margin_, h = height_ + 2 * margin_ + legend_height_;
    out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 " << w
        << " " << h << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        << os_.str() << "</svg>\n";
    return out.str();
  }
  const Bounds& bounds() const { return b_; }
  double scale() const { return scale_; }
  double width() const { return width_; }
  double height() const { return height_; }
  double margin() const { return margin_; }

 private:
  Bounds b_;
  double scale_ = 1, width_ = 0, height_ = 0, margin_ = 20, legend_height_ = 30;
  std::ostringstream os_;
};

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

// ---------------------------------------------------------------- map layers

// One colour per map layer (cycled past eight); drawn at kLayerOpacity so lower layers show through.
constexpr const char* kLayerColors[] = {"#8d99ae", "#e76f51", "#2a9df4", "#e9c46a",
                                        "#2a9d8f", "#9b5de5", "#f15bb5", "#6a994e"};
constexpr double kLayerOpacity = 0.45;
const char* layer_color(int c) { return kLayerColors[c % (sizeof kLayerColors / sizeof kLayerColors[0])]; }

// The map's pixel -> SVG transform (an SVG matrix(a b c d e f)) through the inverse of the
// homography's affine part (pixel = A * world + b); false when A is singular.
bool pixel_to_svg(const SceneMap& map, const Svg& svg, double m[6]) {
  const auto& H = map.homography;
  const double det = H[0][0] * H[1][1] - H[0][1] * H[1][0];
  if (!std::isfinite(det) || std::abs(det) < 1e-12) return false;
  auto to_svg = [&](double px, double py) {
    const double dx = px - H[0][2], dy = py - H[1][2];
    const double wx = (H[1][1] * dx - H[0][1] * dy) / det, wy = (-H[1][0] * dx + H[0][0] * dy) / det;
    return Point{svg.X(wx), svg.Y(wy)};
  };
  const Point o = to_svg(0, 0), ex = to_svg(1, 0), ey = to_svg(0, 1);
  const double out[6] = {
      ex.first - o.first, ex.second - o.second, ey.first - o.first, ey.second - o.second, o.first, o.second};
  std::copy(out, out + 6, m);
  return true;
}

struct PixelBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [x0, x1) x [y0, y1)
};

// The raster pixels under the plotted world bounds.
PixelBox pixels_under(const SceneMap& map, const Bounds& b) {
  const auto& H = map.homography;
  double px0 = 1e300, py0 = 1e300, px1 = -1e300, py1 = -1e300;
  for (double x : {b.x0, b.x1})
    for (double y : {b.y0, b.y1}) {
      const double px = H[0][0] * x + H[0][1] * y + H[0][2], py = H[1][0] * x + H[1][1] * y + H[1][2];
      px0 = std::min(px0, px), px1 = std::max(px1, px), py0 = std::min(py0, py), py1 = std::max(py1, py);
    }
  auto clamp = [](double v, int hi) { return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(hi))); };
  return {clamp(std::floor(px0), map.size_x), clamp(std::floor(py0), map.size_y), clamp(std::ceil(px1) + 1, map.size_x),
          clamp(std::ceil(py1) + 1, map.size_y)};
}

// One layer's set pixels (>= 128) in `box` as SVG path rectangles in pixel units: runs
// along y merged across consecutive x rows with the same run, sampled every `step` pixels.
std::string layer_path(const SceneMap& map, int c, const PixelBox& box, int step) {
  struct Run {
    int y0, y1, x0;
  };
  const uint8_t* layer = map.data + static_cast<size_t>(c) * map.size_x * map.size_y;
  std::ostringstream d;
  auto emit = [&](const Run& r, int x1) {
    d << "M" << r.x0 << " " << r.y0 << "h" << x1 - r.x0 << "v" << r.y1 - r.y0 << "h" << r.x0 - x1 << "z";
  };
  std::vector<Run> open, next;
  for (int x = box.x0; x < box.x1 + step; x += step) {
    next.clear();
    if (x < box.x1) {
      const uint8_t* row = layer + static_cast<size_t>(x) * map.size_y;
      for (int y = box.y0; y < box.y1;) {
        if (row[y] < 128) {
          y += step;
          continue;
        }
        const int y0 = y;
        while (y < box.y1 && row[y] >= 128) y += step;
        next.push_back({y0, std::min(y, box.y1), x});
      }
    }
    // Extend the runs that continue unchanged, close the others.
    const int end = std::min(x, box.x1);
    size_t j = 0;
    for (Run& r : next) {
      while (j < open.size() && open[j].y0 < r.y0) emit(open[j++], end);
      if (j < open.size() && open[j].y0 == r.y0 && open[j].y1 == r.y1) r.x0 = open[j++].x0;
    }
    while (j < open.size()) emit(open[j++], end);
    open.swap(next);
  }
  return d.str();
}

// False (nothing drawn) when the homography cannot be inverted or is not finite.
bool draw_map(const SceneMap& map, Svg& svg) {
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(map.homography[r][c])) return false;
  double m[6];
  if (!pixel_to_svg(map, svg, m)) return false;
  const PixelBox box = pixels_under(map, svg.bounds());
  const int step = std::max(1, (std::max(box.x1 - box.x0, box.y1 - box.y0) + 999) / 1000);
  std::ostringstream os;
  os << "<clipPath id=\"plot-area\"><rect x=\"" << svg.margin() << "\" y=\"" << svg.margin() << "\" width=\""
     << svg.width() << "\" height=\"" << svg.height() << "\"/></clipPath>\n"
     << "<g clip-path=\"url(#plot-area)\"><g transform=\"matrix(" << m[0] << " " << m[1] << " " << m[2] << " " << m[3]
     << " " << m[4] << " " << m[5] << ")\" shape-rendering=\"crispEdges\">\n";
  for (int c = 0; c < map.channels; ++c)
    os << "<path id=\"map-layer-" << c << "\" fill=\"" << layer_color(c) << "\" fill-opacity=\"" << kLayerOpacity
       << "\" d=\"" << layer_path(map, c, box, step) << "\"/>\n";
  os << "</g></g>\n";
  svg.raw(os.str());
  return true;
}

// ---------------------------------------------------------------- agents

struct AgentDrawing {
  std::string id;
  Path history, future, ml;  // future: ground truth, or the robot's plan
  std::vector<std::pair<float, Path>> modes;
  double heading = 0;
  bool has_heading = false;  // drawn as a vehicle box
  bool is_robot = false;
};

// Index of the "heading.°" state dimension of `type`, or -1.
int heading_index(const Model& model, std::string_view type) {
  for (const NodeTypeDef& nt : model.environment.node_types) {
    if (nt.name != type) continue;
    for (size_t i = 0; i < nt.state.size(); ++i)
      if (nt.state[i].quantity == "heading" && nt.state[i].axis == "\xC2\xB0") return static_cast<int>(i);
  }
  return -1;
}

// History t-hist..t and future t+1..t+horizon of one track, with its heading at t.
AgentDrawing track_drawing(const Model& model, const AgentTrack& track, int t, int hist, int horizon, Bounds& b) {
  AgentDrawing d;
  d.id = std::string(track.id);
  d.is_robot = track.is_robot;
  for (int s = t - hist; s <= t + horizon; ++s) {
    if (!SceneInputs::present(track, s)) continue;
    const double* st = SceneInputs::state_at(track, s);
    (s <= t ? d.history : d.future).emplace_back(st[0], st[1]);
    b.add(st[0], st[1]);
  }
  if (!d.history.empty()) d.future.insert(d.future.begin(), d.history.back());
  const int h = heading_index(model, track.type);
  if (h >= 0 && h < track.state_dim && SceneInputs::present(track, t)) {
    d.has_heading = true;
    d.heading = SceneInputs::state_at(track, t)[h];
  }
  return d;
}

void add_predicted_paths(const Prediction& out, size_t a, AgentDrawing& d, Bounds& b) {
  const int PH = out.horizon(), K = out.num_modes();
  d.ml.push_back(d.history.back());
  for (int k = 0; k < PH; ++k) d.ml.emplace_back(out.most_likely(a)[2 * k], out.most_likely(a)[2 * k + 1]);
  for (int z = 0; z < K; ++z) {
    Path m{d.history.back()};
    for (int k = 0; k < PH; ++k) {
      m.emplace_back(out.mode(a, z)[2 * k], out.mode(a, z)[2 * k + 1]);
      b.add(m.back().first, m.back().second);
    }
    d.modes.emplace_back(out.pz(a)[z], std::move(m));
  }
}

constexpr const char* kRobotColor = "#7b2cbf";
constexpr double kVehicleLength = 4.5, kVehicleWidth = 1.9;  // metres, a typical car

void draw_vehicle(Svg& svg, const AgentDrawing& d, const char* fill, const char* stroke) {
  const auto [x, y] = d.history.back();
  const double c = std::cos(d.heading), s = std::sin(d.heading);
  Path corners;
  for (auto [l, w] : {Point{1, 1}, Point{1, -1}, Point{-1, -1}, Point{-1, 1}}) {
    const double dl = l * kVehicleLength / 2, dw = w * kVehicleWidth / 2;
    corners.emplace_back(x + c * dl - s * dw, y + s * dl + c * dw);
  }
  svg.polygon(corners, fill, stroke);
  // The front: a line across the box's leading edge shows the heading.
  Path front{corners[0], corners[1]};
  svg.polyline(front, "#ffffff", 2.0, 1.0);
  const std::string label = !d.is_robot ? d.id : d.id == "ego" ? "ego" : "ego " + d.id;
  svg.text(svg.X(x) + 10, svg.Y(y) - 12, xml_escape(label), 11, d.is_robot ? kRobotColor : "#10242c");
}

// An agent the model does not predict (the robot, or a neighbour-only type): its track and position.
void draw_context_agent(Svg& svg, const AgentDrawing& d) {
  const char* color = d.is_robot ? kRobotColor : "#b0b0b0";
  svg.polyline(d.history, color, 2.0, 0.8);
  svg.polyline(d.future, color, 2.0, 0.8, "6,4");
  if (d.has_heading)
    draw_vehicle(svg, d, color, d.is_robot ? "#3c096c" : "#808080");
  else
    svg.circle(d.history.back().first, d.history.back().second, 3.5, color);
}

void draw_predicted_agent(Svg& svg, const AgentDrawing& d) {
  svg.polyline(d.history, "#777777", 2.5, 1.0);
  svg.polyline(d.future, "#2a9d3a", 2.0, 1.0, "6,4");
  svg.polyline(d.ml, "#d62828", 2.5, 1.0);
  if (d.has_heading)
    draw_vehicle(svg, d, d.is_robot ? kRobotColor : "#264653", d.is_robot ? "#3c096c" : "#10242c");
  else
    svg.circle(d.history.back().first, d.history.back().second, 3.5, "#222222");
}

// The scale bar and the legend line under the plot (the same as before maps for raw ETH/UCY scenes).
void draw_scale_and_legend(Svg& svg, long t, size_t num_predicted) {
  const Bounds& b = svg.bounds();
  const double target = (b.x1 - b.x0) / 5;  // the round length closest to a fifth of the width
  double bar = 1;
  for (double c : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0})
    if (c <= target) bar = c;
  const double y = svg.height() + svg.margin() + 15, x = svg.margin();
  std::ostringstream sb;
  sb << "<line x1=\"" << x << "\" y1=\"" << y << "\" x2=\"" << x + bar * svg.scale() << "\" y2=\"" << y
     << "\" stroke=\"black\" stroke-width=\"3\"/>\n";
  svg.raw(sb.str());
  char label[256];
  std::snprintf(label, sizeof label, "%g m", bar);
  svg.text(x + bar * svg.scale() + 8, y + 4, label);
  std::snprintf(label, sizeof label,
                "t = %ld, %zu agents: history (grey), ground truth (green), modes by p(z|x) (blue), most likely (red)",
                t, num_predicted);
  svg.text(x + bar * svg.scale() + 70, y + 4, label, 11);
}

// Legend lines under the scale bar's, for scenes with a map, vehicles or agents the model does
// not predict: the map layers (by the scene's map.layers names, else by number), then the markers.
int scene_legend_lines(const SceneMap* map) { return map ? 2 : 1; }

void draw_scene_legend(Svg& svg, const SceneMap* map, const std::vector<std::string>& layer_names) {
  double y = svg.height() + svg.margin() + 33;
  if (map) {
    double x = svg.margin();
    svg.text(x, y + 4, "map layers:", 11);
    x += 68;
    std::ostringstream os;
    for (int c = 0; c < map->channels; ++c) {
      const std::string name = c < static_cast<int>(layer_names.size()) ? layer_names[c] : std::to_string(c);
      os.str("");
      os << "<rect x=\"" << x << "\" y=\"" << y - 6 << "\" width=\"12\" height=\"12\" fill=\"" << layer_color(c)
         << "\" fill-opacity=\"" << kLayerOpacity << "\"/>\n";
      svg.raw(os.str());
      svg.text(x + 16, y + 4, xml_escape(name), 11);
      x += 16 + 6.0 * static_cast<double>(name.size()) + 16;  // about 6 px per character at 11 px
    }
    y += 18;
  }
  svg.text(svg.margin(), y + 4,
           "boxes: vehicles along their heading (white edge: front); dots: pedestrians; purple: the ego robot and its "
           "plan; light grey: agents the model does not predict",
           11);
}

// ---------------------------------------------------------------- command

struct PlotArgs {
  std::string model_path, data_path, out_path, derivative_arg = "central";
  bool have_derivative = false;
  long t = -1;
};

// plot's words since before CLI11, which took every argument for an option with a value.
constexpr UsageMessage kIncomplete{"unexpected or incomplete argument '{arg}'"};
constexpr UsageErrors kUsageErrors{{"unknown option '{arg}'"}, kIncomplete, {}, kIncomplete};

// Fills `a`; returns -1 to go on, else the exit code.
int parse_args(int argc, char** argv, PlotArgs& a) {
  ArgParser args("plot", print_help, kUsageErrors);
  args.text("--model", a.model_path);
  args.text("--data", a.data_path);
  args.text("-o,--output", a.out_path);
  args.text("--derivative", a.derivative_arg, &a.have_derivative);
  args.integer("--t", a.t, 0, std::numeric_limits<int>::max(), "{arg} needs a non-negative integer");
  if (auto exit = args.parse(argc, argv)) return *exit;
  if (a.model_path.empty() || a.data_path.empty() || a.out_path.empty() || a.t < 0) {
    std::cerr << "trajrt plot: --model, --data, --t and -o are required (--derivative central|causal)\n";
    return kExitUsage;
  }
  if (a.have_derivative && data::scene_file_kind(a.data_path) != data::SceneFileKind::raw) {
    std::cerr << "trajrt plot: --derivative applies to raw ETH/UCY files; a JSON scene or .pkl carries its states\n";
    return kExitUsage;
  }
  return -1;
}

int run(int argc, char** argv) {
  PlotArgs args;
  if (const int rc = parse_args(argc, argv, args); rc >= 0) return rc;
  const long t = args.t;
  data::Derivative derivative;
  if (!data::parse_derivative(args.derivative_arg, derivative)) {
    std::cerr << "trajrt plot: --derivative must be central or causal, got '" << args.derivative_arg << "'\n";
    return kExitUsage;
  }
  auto model = Model::load(args.model_path);
  if (!model.ok()) {
    std::cerr << "trajrt plot: " << model.status() << "\n";
    return kExitUsage;
  }
  auto scene =
      data::read_scene_file(args.data_path, derivative, (*model)->environment.dt, data::pedestrian_state(**model));
  if (!scene.ok()) {
    std::cerr << "trajrt plot: " << scene.status() << "\n";
    return kExitUsage;
  }
  PredictorOptions po;
  po.max_agents = std::max<size_t>(scene->agents.size(), 1);
  po.max_neighbors = po.max_agents;
  po.max_samples = 0;
  auto predictor = Predictor::create(*model, po);
  if (!predictor.ok()) {
    std::cerr << "trajrt plot: " << predictor.status() << "\n";
    return kExitUsage;
  }
  Prediction out = (*predictor)->make_prediction();
  PredictRequest request;
  request.all_modes = true;
  const Scene view = scene->scene();
  if (Status s = (*predictor)->predict(view, static_cast<int>(t), request, out); !s.ok()) {
    std::cerr << "trajrt plot: " << s << "\n";
    return kExitUsage;
  }
  if (out.num_agents() == 0) {
    std::cerr << "trajrt plot: no agent to predict at t = " << t << "\n";
    return kExitUsage;
  }
  const Model& m = **model;
  const int PH = out.horizon(), hist = m.hyperparameters.maximum_history_length;
  Bounds b;
  std::vector<AgentDrawing> predicted, context;
  std::vector<bool> is_predicted(view.num_agents, false);
  for (size_t a = 0; a < out.num_agents(); ++a) {
    const size_t index = out.agent(a).scene_index;
    is_predicted[index] = true;
    predicted.push_back(track_drawing(m, view.agents[index], static_cast<int>(t), hist, PH, b));
    add_predicted_paths(out, a, predicted.back(), b);
  }
  // The robot and the types the model only sees as neighbours, where present at t.
  for (size_t i = 0; i < view.num_agents; ++i) {
    const AgentTrack& track = view.agents[i];
    if (is_predicted[i] || !SceneInputs::present(track, static_cast<int>(t))) continue;
    if (track.is_robot || !m.graph().find_agent(track.type))
      context.push_back(track_drawing(m, track, static_cast<int>(t), hist, PH, b));
  }
  const bool any_vehicle =
      std::any_of(predicted.begin(), predicted.end(), [](const AgentDrawing& d) { return d.has_heading; });
  const bool scene_legend = view.map || any_vehicle || !context.empty();
  b.x0 -= 1, b.y0 -= 1, b.x1 += 1, b.y1 += 1;
  Svg svg(b, 900);
  svg.set_legend_lines(scene_legend ? 1 + scene_legend_lines(view.map) : 1);
  if (view.map && !draw_map(*view.map, svg))
    std::cerr << "trajrt plot: warning: the map's homography has no finite inverse; the map is not drawn\n";
  for (const AgentDrawing& d : context) draw_context_agent(svg, d);
  for (const AgentDrawing& d : predicted) {
    for (const auto& [prob, path] : d.modes)
      if (prob > 1e-3) svg.polyline(path, "#1f5fbf", 1.5, std::min(1.0, 0.15 + 2.0 * prob));
  }
  for (const AgentDrawing& d : predicted) draw_predicted_agent(svg, d);
  draw_scale_and_legend(svg, t, out.num_agents());
  if (scene_legend) draw_scene_legend(svg, view.map, scene->map_layers);
  std::ofstream f(args.out_path);
  f << svg.str();
  if (!f) {
    std::cerr << "trajrt plot: cannot write " << args.out_path << "\n";
    return kExitUsage;
  }
  std::cout << "wrote " << args.out_path << " (" << out.num_agents() << " agents)\n";
  return kExitOk;
}

}  // namespace

const Command kPlotCommand{"plot", "draw one scene timestep with the predicted modes as SVG", run, print_help};

}  // namespace trajrt::cli
