// trajrt plot --model M.trajrt --data FILE --t T -o scene.svg [--derivative central|causal]
// One scene timestep as an SVG: every predicted agent's history, ground-truth
// future, its latent modes (opacity by p(z|x)), the most likely path, a scale bar.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "eth_ucy_reader.h"
#include "trajrt/predictor.h"
#include "trajrt/scene_inputs.h"

namespace trajrt::cli {
namespace {

void print_help(std::ostream& os) {
  os << "usage: trajrt plot --model M.trajrt --data FILE --t T -o OUT.svg [--derivative central|causal]\n"
        "\n"
        "Draws scene timestep T of a raw ETH/UCY file: for every agent predicted at T its\n"
        "history (grey), ground-truth future (green, dashed, where the file has it), the\n"
        "latent modes (blue, opacity by p(z|x)) and the most likely path (red); plus a\n"
        "scale bar. The SVG needs nothing but a browser.\n"
        "\n"
        "  --model M          the converted model\n"
        "  --data FILE        raw ETH/UCY tracker file\n"
        "  --t T              scene timestep to draw\n"
        "  -o, --output F     the SVG to write\n"
        "  --derivative D     central (default) or causal\n"
        "  --help             show this help\n";
}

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
  void polyline(const std::vector<std::pair<double, double>>& pts, const char* color, double width, double opacity,
                const char* dash = nullptr) {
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
  void text(double px, double py, const std::string& s, int size = 12) {
    os_ << "<text x=\"" << px << "\" y=\"" << py << "\" font-family=\"sans-serif\" font-size=\"" << size << "\">" << s
        << "</text>\n";
  }
  void raw(const std::string& s) { os_ << s; }
  std::string str() const {
    std::ostringstream out;
    out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_ + 2 * margin_ << "\" height=\""
        << height_ + 2 * margin_ + 30 << "\" viewBox=\"0 0 " << width_ + 2 * margin_ << " " << height_ + 2 * margin_ + 30
        << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        << os_.str() << "</svg>\n";
    return out.str();
  }
  double scale() const { return scale_; }
  double height() const { return height_; }
  double margin() const { return margin_; }

 private:
  Bounds b_;
  double scale_ = 1, width_ = 0, height_ = 0, margin_ = 20;
  std::ostringstream os_;
};

int run(int argc, char** argv) {
  std::string model_path, data_path, out_path, derivative_arg = "central";
  long t = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      print_help(std::cout);
      return kExitOk;
    }
    if (i + 1 >= argc) {
      std::cerr << "trajrt plot: unexpected or incomplete argument '" << arg << "'\n";
      return kExitUsage;
    }
    const std::string v = argv[++i];
    if (arg == "--model") model_path = v;
    else if (arg == "--data") data_path = v;
    else if (arg == "-o" || arg == "--output") out_path = v;
    else if (arg == "--derivative") derivative_arg = v;
    else if (arg == "--t") {
      char* end = nullptr;
      t = std::strtol(v.c_str(), &end, 10);
      if (!end || *end || t < 0) {
        std::cerr << "trajrt plot: --t needs a non-negative integer\n";
        return kExitUsage;
      }
    } else {
      std::cerr << "trajrt plot: unknown option '" << arg << "'\n";
      return kExitUsage;
    }
  }
  data::Derivative derivative;
  if (model_path.empty() || data_path.empty() || out_path.empty() || t < 0 ||
      !data::parse_derivative(derivative_arg, derivative)) {
    std::cerr << "trajrt plot: --model, --data, --t and -o are required (--derivative central|causal)\n";
    return kExitUsage;
  }
  auto model = Model::load(model_path);
  if (!model.ok()) {
    std::cerr << "trajrt plot: " << model.status() << "\n";
    return kExitUsage;
  }
  auto scene = data::read_eth_ucy(data_path, derivative, (*model)->environment.dt, data::pedestrian_state(**model));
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
  const int PH = out.horizon(), K = out.num_modes(), hist = (*model)->hyperparameters.maximum_history_length;
  using Path = std::vector<std::pair<double, double>>;
  struct AgentPaths {
    Path history, future, ml;
    std::vector<std::pair<float, Path>> modes;
  };
  std::vector<AgentPaths> paths(out.num_agents());
  Bounds b;
  for (size_t a = 0; a < out.num_agents(); ++a) {
    const AgentTrack& track = view.agents[out.agent(a).scene_index];
    AgentPaths& p = paths[a];
    for (int s = static_cast<int>(t) - hist; s <= t + PH; ++s) {
      if (!SceneInputs::present(track, s)) continue;
      const double* st = SceneInputs::state_at(track, s);
      (s <= t ? p.history : p.future).emplace_back(st[0], st[1]);
      b.add(st[0], st[1]);
    }
    if (!p.history.empty()) p.future.insert(p.future.begin(), p.history.back());
    p.ml.push_back(p.history.back());
    for (int k = 0; k < PH; ++k) p.ml.emplace_back(out.most_likely(a)[2 * k], out.most_likely(a)[2 * k + 1]);
    for (int z = 0; z < K; ++z) {
      Path m{p.history.back()};
      for (int k = 0; k < PH; ++k) {
        m.emplace_back(out.mode(a, z)[2 * k], out.mode(a, z)[2 * k + 1]);
        b.add(m.back().first, m.back().second);
      }
      p.modes.emplace_back(out.pz(a)[z], std::move(m));
    }
  }
  b.x0 -= 1, b.y0 -= 1, b.x1 += 1, b.y1 += 1;
  Svg svg(b, 900);
  for (const AgentPaths& p : paths) {
    for (const auto& [prob, m] : p.modes)
      if (prob > 1e-3) svg.polyline(m, "#1f5fbf", 1.5, std::min(1.0, 0.15 + 2.0 * prob));
  }
  for (const AgentPaths& p : paths) {
    svg.polyline(p.history, "#777777", 2.5, 1.0);
    svg.polyline(p.future, "#2a9d3a", 2.0, 1.0, "6,4");
    svg.polyline(p.ml, "#d62828", 2.5, 1.0);
    svg.circle(p.history.back().first, p.history.back().second, 3.5, "#222222");
  }
  // Scale bar: the round length closest to a fifth of the width.
  const double target = (b.x1 - b.x0) / 5;
  double bar = 1;
  for (double c : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0}) if (c <= target) bar = c;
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
                t, out.num_agents());
  svg.text(x + bar * svg.scale() + 70, y + 4, label, 11);
  std::ofstream f(out_path);
  f << svg.str();
  if (!f) {
    std::cerr << "trajrt plot: cannot write " << out_path << "\n";
    return kExitUsage;
  }
  std::cout << "wrote " << out_path << " (" << out.num_agents() << " agents)\n";
  return kExitOk;
}

}  // namespace

const Command kPlotCommand{"plot", "draw one scene timestep with the predicted modes as SVG", run, print_help};

}  // namespace trajrt::cli
