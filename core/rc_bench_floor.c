/* rc_bench_floor.c - the P2 step's dependent chain alone. */
#include "core/rc_bench_floor.h"

#include <math.h>

/* one P2 step of the gear: the operations of rc_p2_forces (copysign for the
 * sign, branch-free) on one dependent chain */
static inline double rc_floor_step(const rc_model *m, double F_ax, double w_sl, double w_cc,
                                   double w_tg) {
  double dw = w_sl - w_tg;
  double S = m->stribeck_k * fabs(dw) / F_ax, mu;
  if (S <= m->S1)
    mu = m->mu_solid;
  else if (S >= m->S2)
    mu = m->mu_v;
  else
    mu = m->mu_solid + (m->mu_solid - m->mu_v) * (m->S1 - S) / (m->S2 - m->S1);
  double T_c = copysign(mu * F_ax * m->cone_arm, dw);
  double T_cd = m->k_cd * (w_cc - w_tg * m->i_tg) * m->i_tg;
  double T_d = w_tg == 0.0 ? 0.0 : -copysign(m->T_d0 + m->c_d * fabs(w_tg), w_tg);
  return w_tg + (T_c + T_cd + T_d) / m->J_eq * m->dt;
}

double rc_bench_floor(const rc_model *m, double F_ax, double w_sl, long steps, int chains) {
  double w[RC_FLOOR_CHAINS_MAX];
  if (chains < 1) chains = 1;
  if (chains > RC_FLOOR_CHAINS_MAX) chains = RC_FLOOR_CHAINS_MAX;
  const double w_cc = w_sl * m->i_cg;
  for (int c = 0; c < chains; c++) w[c] = (double)c;
  for (long k = 0; k < steps; k++)
    for (int c = 0; c < chains; c++) w[c] = rc_floor_step(m, F_ax, w_sl, w_cc, w[c]);
  double sum = 0.0;
  for (int c = 0; c < chains; c++) sum += w[c];
  return sum;
}
