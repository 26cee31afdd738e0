#include "telemanip/sim/simulated_remote.hpp"

#include <fmt/format.h>

#include "telemanip/common/config_error.hpp"

namespace telemanip::sim {

void add_simulated_hand_options(OptionTable& t, SimulatedHandOptions& o) {
  t.group("simulated hand (--hand sim; the runner)");
  t.text("--object", o.object, "NAME|FILE.toml", "shipped object NAME (remote_station/objects) or FILE.toml");
  t.number("--servo-kp", o.params.servo_kp_nm_per_rad, "Nm/rad", Range::positive(),
           "simulated hand position servo stiffness");
  t.number("--servo-kv", o.params.servo_kv_nms_per_rad, "Nm s/rad", Range::positive(),
           "simulated hand position servo damping");
  t.number("--tactile-noise", o.params.patch.noise_raw, "raw of 4095", Range::at_least(0),
           "texel noise, standard deviation");
  t.integer("--noslip-iterations", o.params.noslip_iterations, "", Range::closed(0, 100),
            "MuJoCo's noslip solver passes per step (README 'Simulation speed' measures them)");
  t.number("--noslip-tolerance", o.params.noslip_tolerance, "", Range::closed(0, 1),
           "MuJoCo's noslip solver: tolerance that ends its passes early");
  t.integer("--solver-iterations", o.params.solver_iterations, "", Range::closed(1, 1000),
            "MuJoCo's Newton solver: most iterations per step");
  t.number("--solver-tolerance", o.params.solver_tolerance, "", Range::closed(0, 1),
           "MuJoCo's Newton solver: tolerance that ends its iterations");
  t.number("--impratio", o.params.impratio, "", Range::at_least(1),
           "MuJoCo's friction-to-normal impedance ratio (elliptic cones): above 1 the solver holds a contact "
           "inside its cone without noslip");
  t.choice("--friction-cone", o.params.elliptic_cones, {{"elliptic", true}, {"pyramidal", false}},
           "MuJoCo's friction cones");
  t.choice("--pad-contacts", o.params.analytic_pad_contacts, {{"analytic", true}, {"mujoco", false}},
           "pad-column contacts: analytic (closed forms per shape, MuJoCo's MPR where they do not apply) | mujoco "
           "(MPR on the column meshes everywhere, as before)");
  t.choice("--pad-line-contacts", o.params.pad_line_ends, {{"ends", true}, {"columns", false}},
           "with analytic pad contacts, a line contact across the pad gives the solver: ends (the columns where its "
           "depth bends, its load spread back over every column for the pressure image) | columns (a contact per "
           "column in touch, as before)");
}

remote::RemoteParts prepare_simulated_remote(const remote::RemoteControlOptions& control,
                                             const SimulatedHandOptions& sim) {
  return prepare_simulated_remote(load_object(sim.object), control.station, sim.params);
}

remote::RemoteParts prepare_simulated_remote(const ObjectSpec& object, remote::RemoteStationConfig config,
                                             const MujocoHandParams& params) {
  auto hand = std::make_unique<MujocoHand>(object, params);
  if (hand->configure(remote::kServoPeriodS) != HandStatus::kOk || hand->activate() != HandStatus::kOk) {
    throw ConfigError("hand '" + hand->name() + "' failed to configure/activate");
  }
  remote::RemoteParts parts;
  parts.object_name = object.name;
  parts.object_description =
      fmt::format("'{}' ({}, {:.0f} g, mu {})", object.name, object.shape, object.mass_kg * 1e3, object.friction);
  parts.config = config;
  parts.config.pregrasp = hand->pregrasp_pose();
  parts.config.pregrasp_tilt_rad = params.pregrasp_tilt_rad;
  parts.simulation = hand.get();
  parts.hand = std::move(hand);
  return parts;
}

}  // namespace telemanip::sim
