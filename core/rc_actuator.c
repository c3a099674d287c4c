/* rc_actuator.c - valve table, pressure lag, dead time. */
#include "core/rc_actuator.h"

#include <string.h>

#include "core/rc_phys.h"

double rc_valve_pressure(const rc_model *m, double I_abs) {
  const double *tI = m->table_I, *tp = m->table_p;
  int n = m->n_table;
  double p;
  if (I_abs <= tI[0]) {
    p = tp[0];
  } else if (I_abs >= tI[n - 1]) {
    p = tp[n - 1];
  } else {
    int i = 0;
    while (I_abs > tI[i + 1]) i++;
    p = rc_phys_valve_segment(I_abs, tI[i], tp[i], tp[i + 1] - tp[i], tI[i + 1] - tI[i]);
  }
  return rc_phys_valve_cap(p, m->p_max);
}

void rc_actuator_reset(const rc_model *m, rc_actuator *a) {
  a->p = 0.0;
  a->head = 0;
  a->I_last = 0.0;
  a->p_last = 0.0;
  memset(a->I_delay, 0, (size_t)m->n_dead * sizeof a->I_delay[0]);
}

double rc_actuator_step(const rc_model *m, rc_actuator *a, double I) {
  /* dead time: the valve sees the current commanded n_dead steps ago */
  if (m->n_dead > 0) {
    double I_late = a->I_delay[a->head];
    a->I_delay[a->head] = I;
    a->head = a->head + 1 == m->n_dead ? 0 : a->head + 1;
    I = I_late;
  }
  /* the current is held between controller samples: look the table up on change */
  if (I != a->I_last) {
    double p_abs = rc_valve_pressure(m, I < 0.0 ? -I : I);
    a->p_last = rc_phys_valve_signed(I, p_abs);
    a->I_last = I;
  }
  double p_cmd = a->p_last;
  /* first-order lag, integrated exactly per step */
  a->p = rc_phys_pressure_lag(m->lag < 1.0, a->p, p_cmd, m->lag);
  return a->p * m->A_piston;
}
