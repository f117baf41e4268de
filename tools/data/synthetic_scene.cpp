#include "synthetic_scene.h"

#include <cmath>
#include <random>
#include <string>

#include "eth_ucy_reader.h"

namespace trajrt::data {

OwnedScene synthetic_pedestrian_scene(size_t agents, int steps, double dt, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  OwnedScene scene;
  scene.name = "synthetic";
  scene.dt = dt;
  const size_t side = static_cast<size_t>(std::ceil(std::sqrt(static_cast<double>(agents))));
  std::vector<double> px(static_cast<size_t>(steps)), py(px), vx(px), vy(px), ax(px), ay(px);
  for (size_t i = 0; i < agents; ++i) {
    const double x0 = 1.6 * static_cast<double>(i % side) + 0.3 * u(rng);
    const double y0 = 1.6 * static_cast<double>(i / side) + 0.3 * u(rng);
    const double heading = 3.14159 * u(rng), speed = 1.3 + 0.3 * u(rng), turn = 0.15 * u(rng);
    for (int k = 0; k < steps; ++k) {
      const double h = heading + turn * k;
      px[static_cast<size_t>(k)] = (k ? px[static_cast<size_t>(k - 1)] : x0) + speed * dt * std::cos(h);
      py[static_cast<size_t>(k)] = (k ? py[static_cast<size_t>(k - 1)] : y0) + speed * dt * std::sin(h);
    }
    const size_t n = static_cast<size_t>(steps);
    derivative_of(px.data(), n, dt, Derivative::causal, vx.data());
    derivative_of(py.data(), n, dt, Derivative::causal, vy.data());
    derivative_of(vx.data(), n, dt, Derivative::causal, ax.data());
    derivative_of(vy.data(), n, dt, Derivative::causal, ay.data());
    OwnedAgent a;
    a.id = "s" + std::to_string(i);
    a.type = "PEDESTRIAN";
    a.first_timestep = 0;
    a.state_dim = 6;
    for (size_t k = 0; k < n; ++k)
      for (double v : {px[k], py[k], vx[k], vy[k], ax[k], ay[k]}) a.states.push_back(v);
    scene.agents.push_back(std::move(a));
  }
  scene.rebuild_tracks();
  return scene;
}

}  // namespace trajrt::data
