#pragma once
// What the remote station reports about a run, apart from its decisions: the CSV row of each
// Checker slot, the reading against the simulator's truth, and the summary's holding and slip
// figures. It watches; it never decides, and nothing it computes goes back into the loop. No
// allocation per call (the row goes through the recorder's ring).
#include <array>
#include <cstdint>

#include "telemanip/common/csv_recorder.hpp"
#include "telemanip/common/json_writer.hpp"
#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/protocol/messages.hpp"
#include "telemanip/remote/checker.hpp"
#include "telemanip/remote/contact_estimator.hpp"
#include "telemanip/remote/gamma_estimator.hpp"
#include "telemanip/remote/hand_simulation.hpp"
#include "telemanip/remote/holding_statistics.hpp"
#include "telemanip/remote/slip_statistics.hpp"

namespace telemanip::remote {

struct RemoteStatus;

// The command as the station holds it, for the holding figures.
struct CommandSeen {
  bool have_command = false;
  double gamma_l_rad = 0.0;  // the operator's command, not the port's target
};

class TelemetryObserver {
 public:
  // truth and recorder may be null (a real hand; no CSV).
  TelemetryObserver(double f_d_n, double force_band_n, double checker_period_s, const SimulationTruth* truth,
                    CsvRecorder* recorder);

  bool has_truth() const { return truth_ != nullptr; }
  // The detector raised a slip alarm at now_ns.
  void slip_alarm(std::int64_t now_ns) { slip_stats_.alarm(now_ns); }
  // One holding iteration: the reading against the truth (into the status's truth fields) and
  // the summary's samples.
  void holding_iteration(const std::array<ContactEstimate, 2>& sensed, const CheckerOutput& out, std::int64_t now_ns,
                         CommandSeen command, const GammaEstimator& estimator, double last_rotation_sign,
                         RemoteStatus& status);
  // The CSV row of one Checker slot.
  void record(std::int64_t now_ns, const CheckerOutput& out, const HandJoints& q, const RemoteStatus& status,
              const GammaEstimator& estimator, const protocol::MessageReceiver<protocol::CommandMsg>& commands);
  // The holding and slip figures into the summary's grasp block.
  void add_to(JsonObject& grasp, double mu_hat) const;

 private:
  void compare_with_truth(const std::array<ContactEstimate, 2>& sensed, RemoteStatus& status) const;

  const SimulationTruth* truth_;
  CsvRecorder* recorder_;
  HoldingStatistics holding_stats_;
  SlipStatistics slip_stats_;
};

}  // namespace telemanip::remote
