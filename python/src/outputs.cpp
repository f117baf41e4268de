#include "outputs.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstring>

namespace py = pybind11;

namespace trajrt::python {
namespace {

static_assert(sizeof(Gaussian2) == 6 * sizeof(float), "Gaussian2 must be 6 packed floats");
static_assert(sizeof(ControlGaussian) == 5 * sizeof(float), "ControlGaussian must be 5 packed floats");
static_assert(sizeof(MixtureComponent) == 7 * sizeof(float), "MixtureComponent must be 7 packed floats");

template <typename T>
py::array_t<T> empty(std::vector<py::ssize_t> shape) {
  return py::array_t<T>(shape);
}

// One array of shape `shape` copied from as many contiguous floats at `src`.
py::array_t<float> copy_floats(const float* src, std::vector<py::ssize_t> shape) {
  py::array_t<float> a = empty<float>(std::move(shape));
  if (a.size() > 0) std::memcpy(a.mutable_data(), src, static_cast<size_t>(a.size()) * sizeof(float));
  return a;
}

// Per-agent blocks of `per_agent` floats from `block(a)` into one [A, ...] array.
template <typename Block>
py::array_t<float> gather_floats(size_t A, size_t per_agent, std::vector<py::ssize_t> shape, Block block) {
  py::array_t<float> arr = empty<float>(std::move(shape));
  float* dst = arr.mutable_data();
  for (size_t a = 0; a < A; ++a) std::memcpy(dst + a * per_agent, block(a), per_agent * sizeof(float));
  return arr;
}

void add_modes(py::dict& d, const Prediction& out, size_t A) {
  const auto M = static_cast<py::ssize_t>(out.num_modes()), PH = static_cast<py::ssize_t>(out.horizon());
  const auto n = static_cast<py::ssize_t>(A);
  const size_t m = static_cast<size_t>(M);
  d["pz"] = gather_floats(A, m, {n, M}, [&](size_t a) { return out.pz(a); });
  d["pz_unpruned"] = gather_floats(A, m, {n, M}, [&](size_t a) { return out.pz_unpruned(a); });
  const auto N = static_cast<py::ssize_t>(out.latent_n()), K = static_cast<py::ssize_t>(out.latent_k());
  d["latent_pz"] = gather_floats(A, static_cast<size_t>(N * K), {n, N, K}, [&](size_t a) { return out.latent_pz(a); });
  d["modes"] =
      gather_floats(A, m * static_cast<size_t>(PH) * 2, {n, M, PH, 2}, [&](size_t a) { return out.mode(a, 0); });
  d["mode_controls"] = gather_floats(A, m * static_cast<size_t>(PH) * 5, {n, M, PH, 5},
                                     [&](size_t a) { return &out.mode_controls(a, 0)->mu[0]; });
  py::array_t<bool> kept = empty<bool>({n, M});
  py::array_t<int> num_kept = empty<int>({n});
  py::array_t<float> dropped = empty<float>({n}), covered = empty<float>({n});
  for (size_t a = 0; a < A; ++a) {
    for (int k = 0; k < out.num_modes(); ++k) kept.mutable_data()[a * m + static_cast<size_t>(k)] = out.mode_kept(a, k);
    num_kept.mutable_data()[a] = out.num_kept_modes(a);
    dropped.mutable_data()[a] = out.dropped_mass(a);
    covered.mutable_data()[a] = out.covered_mass(a);
  }
  d["mode_kept"] = kept;
  d["num_kept_modes"] = num_kept;
  d["dropped_mass"] = dropped;
  d["covered_mass"] = covered;
}

void add_full_distribution(py::dict& d, const Prediction& out, size_t A) {
  const auto M = static_cast<py::ssize_t>(out.num_modes()), PH = static_cast<py::ssize_t>(out.horizon());
  const auto n = static_cast<py::ssize_t>(A);
  const size_t rows = static_cast<size_t>(PH * M);
  py::array_t<float> w = empty<float>({n, PH, M}), mus = empty<float>({n, PH, M, 2}),
                     covs = empty<float>({n, PH, M, 2, 2});
  py::array_t<bool> in_position = empty<bool>({n});
  for (size_t a = 0; a < A; ++a) {
    const MixtureComponent* c = out.full_distribution(a, 0);  // [PH][M] contiguous per agent
    for (size_t r = 0; r < rows; ++r) {
      w.mutable_data()[a * rows + r] = c[r].log_weight;
      std::memcpy(mus.mutable_data() + (a * rows + r) * 2, c[r].gaussian.mu, 2 * sizeof(float));
      std::memcpy(covs.mutable_data() + (a * rows + r) * 4, c[r].gaussian.cov, 4 * sizeof(float));
    }
    in_position.mutable_data()[a] = out.full_distribution_in_position_space(a);
  }
  d["full_log_weights"] = w;
  d["full_mus"] = mus;
  d["full_covs"] = covs;
  d["full_in_position_space"] = in_position;
}

void add_ml_distribution(py::dict& d, const Prediction& out, size_t A) {
  const auto PH = static_cast<py::ssize_t>(out.horizon());
  const auto n = static_cast<py::ssize_t>(A);
  const size_t ph = static_cast<size_t>(PH);
  py::array_t<float> mus = empty<float>({n, PH, 2}), covs = empty<float>({n, PH, 2, 2});
  for (size_t a = 0; a < A; ++a) {
    const Gaussian2* g = out.most_likely_distribution(a);
    for (size_t k = 0; k < ph; ++k) {
      std::memcpy(mus.mutable_data() + (a * ph + k) * 2, g[k].mu, 2 * sizeof(float));
      std::memcpy(covs.mutable_data() + (a * ph + k) * 4, g[k].cov, 4 * sizeof(float));
    }
  }
  d["ml_mus"] = mus;
  d["ml_covs"] = covs;
  d["ml_controls"] =
      gather_floats(A, ph * 5, {n, PH, 5}, [&](size_t a) { return &out.most_likely_controls(a)->mu[0]; });
}

}  // namespace

py::dict prediction_to_dict(const Model& model, const Prediction& out, const PredictRequest& request,
                            const std::vector<std::string>& agent_ids) {
  const size_t A = out.num_agents();
  const auto n = static_cast<py::ssize_t>(A);
  const auto PH = static_cast<py::ssize_t>(out.horizon());
  py::dict d;
  py::list ids, types;
  py::array_t<int64_t> scene_index = empty<int64_t>({n});
  py::array_t<int> z = empty<int>({n});
  py::array_t<float> heading = empty<float>({n});
  for (size_t a = 0; a < A; ++a) {
    const AgentPrediction& p = out.agent(a);
    ids.append(agent_ids[a]);
    types.append(model.graph().agents[static_cast<size_t>(p.agent_type)].node_type);
    scene_index.mutable_data()[a] = static_cast<int64_t>(p.scene_index);
    z.mutable_data()[a] = p.most_likely_z;
    heading.mutable_data()[a] = p.initial_heading;
  }
  d["agent_ids"] = ids;
  d["agent_types"] = types;
  d["scene_index"] = scene_index;
  d["most_likely_z"] = z;
  d["initial_heading"] = heading;
  d["num_modes"] = out.num_modes();
  d["horizon"] = out.horizon();
  if (request.most_likely || request.most_likely_distribution) {
    d["ml"] = A ? copy_floats(out.most_likely(0), {n, PH, 2}) : empty<float>({0, PH, 2});
  }
  // The pz arrays come with every request that computes p(z|x).
  if (request.all_modes || request.full_distribution) add_modes(d, out, A);
  if (request.most_likely_distribution) add_ml_distribution(d, out, A);
  if (request.full_distribution) add_full_distribution(d, out, A);
  if (request.num_samples > 0) {
    const auto S = static_cast<py::ssize_t>(out.num_samples());
    d["samples"] =
        gather_floats(A, static_cast<size_t>(S * PH * 2), {n, S, PH, 2}, [&](size_t a) { return out.sample(a, 0); });
  }
  if (request.keep_condition) {
    py::list cond;
    for (size_t a = 0; a < A; ++a) {
      const int X = condition_size(model.graph().agents[static_cast<size_t>(out.agent(a).agent_type)]);
      cond.append(copy_floats(out.condition(a), {static_cast<py::ssize_t>(std::max(X, 0))}));
    }
    d["condition"] = cond;
  }
  return d;
}

}  // namespace trajrt::python
