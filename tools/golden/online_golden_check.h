// Online golden files (`tpp-online-golden-1`, ../shared/trajectron/GOLDEN_FORMAT_ONLINE.md):
// a scene streamed through the original OnlineTrajectron, one record per predicted node
// and step. check_online_golden streams the file's scene through OnlinePredictor in
// incremental mode and compares every record; `trajrt check-golden` dispatches here on
// the file's format.
//
// Fields (absolute tolerances, those of the offline goldens):
//   pz 1e-5 (every type); ml, modes 1e-4 m    pedestrians (and every non-Unicycle type)
//   ml_f64, modes_f64 2e-4 m                  Unicycle (vehicle) nodes: against the records' float64
//                                             twins ml_f64 / modes_f64, as offline (golden_check.h);
//                                             a Unicycle record without them is bad input
//   predicted_nodes 0     steps whose set of predicted node ids differs from the file's
//   lstm_steps 0          records whose history-LSTM input count differs (online_edge_lstm_steps too:
//   edge_lstm_steps 0     records whose per-edge-type LSTM input counts differ)
//   neighbor_ids 0, edge_scaling 1e-6         the online scene graph (online_edges)
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "golden_check.h"
#include "golden_file.h"
#include "trajrt/model_graph.h"
#include "trajrt/online_predictor.h"
#include "trajrt/status.h"

namespace trajrt::golden {

struct OnlineRecord {
  std::string id, type;
  int history_len = 0, lstm_steps = 0;
  Array ml, modes, pz;                          // [PH][2], [K][PH][2], [K]
  Array offline_ml, offline_modes, offline_pz;  // empty when null
  // Unicycle records: the float64 twins of ml, modes, offline_ml, offline_modes.
  Array ml_f64, modes_f64, offline_ml_f64, offline_modes_f64;
  std::map<std::string, GoldenNeighbors> online_edges;  // ids + edge_scaling
  std::map<std::string, int> online_edge_lstm_steps;
};

struct OnlineStep {
  int t = 0;
  std::vector<OnlineRecord> nodes;
};

struct OnlineGoldenFile : GoldenScene {
  std::string path, format, model, derivative;
  int prediction_horizon = 0, first_t = 0, last_t = -1;
  std::vector<OnlineStep> steps;
  // The frame of step t: every node with a state at t, full state rows.
  std::vector<FrameAgent> frame(int t) const;

  static Result<OnlineGoldenFile> load(const std::string& path);
};

// The "format" field of a JSON golden file ("" when unreadable).
std::string golden_format(const std::string& path);

// Streams the file through OnlinePredictor (`encoder`, incremental for the goldens) and
// compares every record. Non-ok Status only for unusable input.
Result<CheckResult> check_online_golden(const std::shared_ptr<const Model>& model, const OnlineGoldenFile& golden,
                                        const char* kernel_path = nullptr);

}  // namespace trajrt::golden
