#include "synthetic_scene.h"

#include <cmath>
#include <random>
#include <string>

#include "eth_ucy_reader.h"

namespace trajrt::data {

Result<OwnedScene> synthetic_pedestrian_scene(size_t agents, int steps, double dt, const std::vector<StateDim>& state,
                                              uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  OwnedScene scene;
  scene.name = "synthetic";
  scene.dt = dt;
  const size_t side = static_cast<size_t>(std::ceil(std::sqrt(static_cast<double>(agents))));
  std::vector<double> px(static_cast<size_t>(steps)), py(px);
  for (size_t i = 0; i < agents; ++i) {
    const double x0 = 1.6 * static_cast<double>(i % side) + 0.3 * u(rng);
    const double y0 = 1.6 * static_cast<double>(i / side) + 0.3 * u(rng);
    const double heading = 3.14159 * u(rng), speed = 1.3 + 0.3 * u(rng), turn = 0.15 * u(rng);
    for (int k = 0; k < steps; ++k) {
      const double h = heading + turn * k;
      px[static_cast<size_t>(k)] = (k ? px[static_cast<size_t>(k - 1)] : x0) + speed * dt * std::cos(h);
      py[static_cast<size_t>(k)] = (k ? py[static_cast<size_t>(k - 1)] : y0) + speed * dt * std::sin(h);
    }
    OwnedAgent a;
    a.id = "s" + std::to_string(i);
    a.type = "PEDESTRIAN";
    a.first_timestep = 0;
    TRAJRT_RETURN_IF_ERROR(pedestrian_rows(px, py, dt, Derivative::causal, state, a));
    scene.agents.push_back(std::move(a));
  }
  scene.rebuild_tracks();
  return scene;
}

OwnedScene synthetic_pedestrian_scene(size_t agents, int steps, double dt, uint64_t seed) {
  // The released layout is always derivable: value() cannot fail here.
  return std::move(synthetic_pedestrian_scene(agents, steps, dt, released_pedestrian_state(), seed)).value();
}

}  // namespace trajrt::data
