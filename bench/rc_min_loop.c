/* rc_min_loop.c - the minimal sync-phase step loop (see rc_min_loop.h). */
#include "bench/rc_min_loop.h"

#include <math.h>

double rc_min_loop(long n) {
  /* the thesis downshift's numbers: cone arm, mu, force, drag, inertia, step;
   * volatile so that the compiler cannot fold them into the loop */
  volatile double v_mu = 0.09, v_F = 560.0, v_arm = 0.035, v_sin = 0.1219,
                  v_cd = 0.0315 * 4.1e-3 / 4.0e-4, v_J = 0.105, v_dt = 1e-5, v_w = 70.0;
  const double mu = v_mu, F = v_F, arm = v_arm / v_sin, cd = v_cd, J = v_J, dt = v_dt;
  double w = v_w, E = 0.0;
  for (long k = 0; k < n; k++) {
    /* cone torque opposing the slip, drag torque, one Euler step, friction work */
    double s = w > 0.0 ? 1.0 : w < 0.0 ? -1.0 : 0.0;
    double T_c = mu * F * arm * s;
    double T_d = cd * w;
    double dw = -(T_c + T_d) / J * dt;
    E += fabs(T_c * w) * dt;
    w += dw;
    /* keep the chain alive past the lock-up: a new slip once it crosses zero */
    if (w * (w - dw) <= 0.0) w = 70.0 + 1e-3 * E;
  }
  return w + 1e-12 * E;
}
