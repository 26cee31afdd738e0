#include <cstdio>
#include <cstdlib>
#include <cmath>
#include "remote_harness.hpp"
using namespace telemanip;
int main(int argc, char** argv) {
  remote::MujocoHandParams hp;
  remote::RemoteStationConfig cfg;
  if (argc > 2) hp.noslip_iterations = std::atoi(argv[2]);
  if (argc > 3) hp.servo_kp_nm_per_rad = std::atof(argv[3]);
  if (argc > 4) cfg.checker_period_s = std::atof(argv[4]);
  if (argc > 5) hp.pregrasp_tilt_rad = cfg.pregrasp_tilt_rad = std::atof(argv[5]) * 3.14159265 / 180;
  test::RemoteHarness h(argc > 1 ? argv[1] : "box40", cfg, hp);
  const double deg = 3.14159265358979 / 180;
  bool ok = h.acquire();
  double t0 = h.now_s();
  size_t first = h.samples.size();
  h.run_until(t0 + 6, [&](double) { return 10 * deg; });
  double gr10 = h.status().gamma_r_rad / deg, tr10 = h.status().gamma_true_rad / deg;
  h.run_until(t0 + 12, [&](double) { return -10 * deg; });
  double grm10 = h.status().gamma_r_rad / deg, trm10 = h.status().gamma_true_rad / deg;
  h.run_until(t0 + 20, [&](double) { return 60 * deg; });
  size_t n = h.samples.size(); double bmax_true_change = 0, brise = NAN; double tr_at_b = NAN;
  for (size_t i = first; i < n; ++i) { auto& s = h.samples[i].status; if (s.b && h.samples[i].t_s > t0 + 12 && std::isnan(brise)) { brise = s.gamma_r_rad / deg; tr_at_b = s.gamma_true_rad/deg; } if (s.b && h.samples[i].t_s > t0+12 && !std::isnan(tr_at_b)) bmax_true_change = std::max(bmax_true_change, std::abs(s.gamma_true_rad/deg - tr_at_b)); }
  h.run_until(t0 + 28, [&](double) { return 0 * deg; });
  int in = 0, tot = 0; double fmin = 99, fmax = 0; bool dropped = false;
  for (size_t i = first; i < h.samples.size(); ++i) { auto& s = h.samples[i].status; ++tot; in += std::abs(s.f_k_n - 5) <= 1.5; fmin = std::min(fmin, s.f_k_n); fmax = std::max(fmax, s.f_k_n); dropped |= s.dropped; }
  std::printf("%s ok=%d t_acq=%.2f | +10: gr %.2f true %.2f | -10: gr %.2f true %.2f | B rise at gr %.2f (true %.2f), true change while B %.2f | back0: gr %.2f true %.2f B %d | band %.3f f[%.2f,%.2f] drop %d\n",
    argv[1], ok, t0, gr10, tr10, grm10, trm10, brise, tr_at_b, bmax_true_change, h.status().gamma_r_rad/deg, h.status().gamma_true_rad/deg, h.status().b, double(in)/tot, fmin, fmax, dropped);
}
