#include <cstdio>
#include <cstdlib>
#include <cmath>
#include "remote_harness.hpp"
using namespace telemanip;
int main(int argc, char** argv) {
  test::RemoteHarness h(argc > 1 ? argv[1] : "box40");
  const double deg = 3.14159265358979 / 180;
  double target = argc > 2 ? std::atof(argv[2]) : 30;
  h.acquire();
  double t0 = h.now_s();
  size_t first = h.samples.size();
  h.run_until(t0 + 8, [&](double t) { return std::min(target, (t - t0) * 4) * deg; });
  for (size_t i = first; i < h.samples.size(); i += 2) {
    auto& s = h.samples[i].status;
    std::printf("gl %6.2f sr %5.2f steps %6.2f t %.2f gr %6.2f tr %5.2f f %.2f d %.1f B %d cause %d b1 %.1f b2 %.1f st %d\n", s.gamma_l_rad / deg, s.s_r, s.gamma_steps_rad / deg, h.samples[i].t_s - t0, s.gamma_r_rad / deg, s.gamma_true_rad / deg, s.f_k_n, s.d_k_mm, s.b, s.b_cause, s.beta1_rad / deg, s.beta2_rad / deg, (int)s.grasp);
  }
}
