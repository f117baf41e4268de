// The options every predictor front end shares (trajrt::PredictorOptions,
// trajrt::OnlineOptions and their C mirrors): one conversion, so that an option added
// to all of them is copied everywhere by adding one line here.
#pragma once

namespace trajrt::detail {

// Copies the fields `From` and `To` share, whatever option struct each is.
template <typename From, typename To>
void copy_shared_options(const From& from, To& to) {
  to.max_agents = from.max_agents;
  to.max_neighbors = from.max_neighbors;
  to.max_samples = from.max_samples;
  to.threads = from.threads;
  to.decoder_tile_rows = from.decoder_tile_rows;
  to.kernel_path = from.kernel_path;
}

}  // namespace trajrt::detail
