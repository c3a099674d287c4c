/* rc_compile.c - the model from a parameter set: table copies in SI, then the
 * derived constants (SPEC 3, 4, 5); and the same model rebuilt over an earlier
 * one without clearing it (a sweep's per-sample build). */
#include "params/rc_compile.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "params/rc_units.h"

/* a value in its documented unit (the table's unit column) to SI */
static double rc_si(rc_param_id id, double value) {
  return rc_units_to_si(value, rc_param_infos[id].unit);
}

/* copy of a row marked SI: reals converted with their unit, the rest as is;
 * a row type without a macro here cannot be marked SI */
#define RC_COPY_SI(type, field, unit) RC_COPY_SI_##type(field, unit)
#define RC_COPY_NO(type, field, unit)
#define RC_COPY_SI_REAL(field, unit) m->field = rc_units_to_si(p->field, unit);
#define RC_COPY_SI_PLAIN_(field) m->field = p->field;
#define RC_COPY_SI_INT(field, unit) RC_COPY_SI_PLAIN_(field)
#define RC_COPY_SI_BOOL(field, unit) RC_COPY_SI_PLAIN_(field)
#define RC_COPY_SI_GEAR(field, unit) RC_COPY_SI_PLAIN_(field)
#define RC_COPY_SI_ENUM_COMMAND(field, unit) RC_COPY_SI_PLAIN_(field)
#define RC_COPY_SI_ENUM_MODE(field, unit) RC_COPY_SI_PLAIN_(field)
#define RC_COPY_SI_ENUM_START(field, unit) RC_COPY_SI_PLAIN_(field)

/* a time T [s] in steps of h [s]: the nearest whole number when T is within
 * 1e-9 (relative) of a multiple of h, else rounded down (floor) or up */
static long rc_steps(double T, double h, bool up) {
  double r = T / h, n = nearbyint(r);
  if (fabs(r - n) <= 1e-9 * (n > 1.0 ? n : 1.0)) return (long)n;
  return (long)(up ? ceil(r) : floor(r));
}

/* ---- oil temperature (SPEC 3.8) ---- */

/* the reference points of Walther's equation [degC] and its constant [mm^2/s] */
#define RC_OIL_T40 40.0
#define RC_OIL_T100 100.0
#define RC_WALTHER_C 0.7
/* temperature of the relative density's reference [degC] */
#define RC_OIL_T15 15.0

/* log10(log10(nu + 0.7)), nu in mm^2/s */
static double rc_walther(double nu) { return log10(log10(nu + RC_WALTHER_C)); }

/* log10 of the absolute temperature of T [degC] */
static double rc_log_tk(double T) { return log10(rc_si(RC_P_T_ref, T)); }

double rc_oil_nu(const rc_params *p, double T) {
  double x40 = rc_log_tk(RC_OIL_T40), x100 = rc_log_tk(RC_OIL_T100);
  double B = (rc_walther(p->nu40) - rc_walther(p->nu100)) / (x100 - x40);
  double A = rc_walther(p->nu40) + B * x40;
  return pow(10.0, pow(10.0, A - B * rc_log_tk(T))) - RC_WALTHER_C;
}

/* nu(T) r(T): kinematic viscosity times relative density [mm^2/s] */
static double rc_oil_nu_r(const rc_params *p, double T) {
  return rc_oil_nu(p, T) * (1.0 - p->alpha_rho * (T - RC_OIL_T15));
}

double rc_oil_factor(const rc_params *p, double T) {
  return rc_oil_nu_r(p, T) / rc_oil_nu_r(p, p->T_ref);
}

/* a signal into a model's pwl that holds zeros past its n (as a cleared model
 * does): nothing written when it already holds this signal, else its points and
 * zeros over what a longer earlier signal left */
static void rc_pwl_from_signal(const rc_signal *s, rc_pwl *out) {
  size_t bytes = (size_t)(s->n > 0 ? s->n : 0) * sizeof s->t[0];
  if (out->n == s->n && !memcmp(out->t, s->t, bytes) && !memcmp(out->v, s->v, bytes)) return;
  for (int i = 0; i < s->n; i++) {
    out->t[i] = s->t[i];
    out->v[i] = s->v[i];
  }
  for (int i = s->n > 0 ? s->n : 0; i < out->n; i++) out->t[i] = out->v[i] = 0.0;
  out->n = s->n;
}

/* the solver's control period and the actuator: valve table, lag, dead time */
static rc_status rc_build_actuator(const rc_params *p, rc_model *m, rc_diag *diag) {
  /* solver */
  m->n_ctrl = (int)lround(p->ctrl_dt / p->dt);
  if (m->n_ctrl < 1) m->n_ctrl = 1;
  m->ctrl_dt = m->n_ctrl * m->dt;

  /* actuator */
  /* the valve table, and zeros over what a longer earlier table left */
  for (int i = 0; i < p->table_I.n; i++) {
    m->table_I[i] = p->table_I.v[i];
    m->table_p[i] = p->table_p.v[i];
  }
  for (int i = p->table_I.n > 0 ? p->table_I.n : 0; i < m->n_table; i++)
    m->table_I[i] = m->table_p[i] = 0.0;
  m->n_table = p->table_I.n;
  m->lag = p->tau_p > 0.0 ? 1.0 - exp(-p->dt / p->tau_p) : 1.0;
  /* rc_params_validate (rc_check_steps) refuses more than RC_DEAD_MAX steps with
   * the key's file and line; here only the guard of the delay line's size */
  m->n_dead = (int)lround(p->t_dead / p->dt);
  if (!(m->n_dead >= 0 && m->n_dead <= RC_DEAD_MAX)) {
    snprintf(diag->msg, sizeof diag->msg,
             "internal: the parameter set did not pass rc_params_validate (actuator.t_dead)");
    return RC_ERR_INTERNAL;
  }
  return RC_OK;
}

/* the clutch drag coefficient: Liu's simplified (4.33) or full (4.32) model */
static double rc_drag_k(const rc_params *p, double mu_cd) {
  switch (p->drag_model) {
    case RC_DRAG_LIU_SIMPLIFIED:
      return p->N_plates * RC_PI * mu_cd * (p->r2 * p->r2 - p->r1 * p->r1) * p->r_m * p->r_m /
             p->h_cd;
    case RC_DRAG_FULL: {
      double re2 = p->r_e * p->r_e, r12 = p->r1 * p->r1;
      return p->N_plates * RC_PI * mu_cd * (re2 * re2 - r12 * r12) / (2.0 * p->h_cd);
    }
    default:
      return 0.0;
  }
}

/* the mechanics: sleeve, fork and detent, cone, chamfers, target gear, drag */
static void rc_build_mechanics(const rc_params *p, rc_model *m) {
  /* sleeve, fork and detent */
  m->M = p->m_fork + p->m_sleeve;
  double tan_theta = tan(rc_si(RC_P_theta, p->theta));
  m->btl_k = p->n_struts * p->k_spring * (p->mu_sl + tan_theta) / (1.0 + p->mu_sl * tan_theta);
  m->btl_dL0 = p->L_spring0 - p->L_spring;

  /* oil temperature: one factor on both viscosities (none: as given; times 1.0
   * changes no bit) */
  double s_oil = p->T_oil.has ? rc_oil_factor(p, p->T_oil.v) : 1.0;
  double mu_oil = p->mu_oil * s_oil, mu_cd = p->mu_cd * s_oil;

  /* cone: hydrodynamic film (4.8)-(4.10), Stribeck (4.11) */
  double alpha = rc_si(RC_P_alpha_c, p->alpha_c);
  m->cone_arm = p->R_c / sin(alpha);
  double b_i = p->b - p->n_grooves * p->a / 2.0;
  double K_CC = 1.0 + (1.0 - p->n_grooves) * p->a / b_i;
  m->hyd_k = K_CC * 4.0 * RC_PI * mu_oil * p->R_c * p->R_c * p->R_c * p->b;
  m->stribeck_k = mu_oil * 4.0 * RC_PI * p->R_c * p->b * sin(alpha);

  /* chamfers (4.12), (4.24), (4.27) */
  double beta = rc_si(RC_P_beta, p->beta);
  m->tan_beta = tan(beta);
  m->c1 = cos(beta) - p->mu_ch * sin(beta);
  m->c2 = sin(beta) + p->mu_ch * cos(beta);
  m->index_k = p->R_sl * (1.0 - p->mu_ch * m->tan_beta) / (p->mu_ch + m->tan_beta);

  /* target gear: ratios and equivalent inertia (4.16) */
  m->i_cg = p->ratio[p->current_gear];
  m->i_tg = p->ratio[p->target_gear];
  double J_red = p->J_red[rc_gear_shaft(p->target_gear)];
  double r = p->inertia_reflection == RC_REFLECT_KINEMATIC ? m->i_tg * m->i_tg
                                                          : 1.0 / (m->i_tg * m->i_tg);
  m->J_eq = p->J_gear[p->target_gear] + J_red * r;

  /* clutch drag */
  m->k_cd = rc_drag_k(p, mu_cd);
}

/* the scenario's speeds and z, the controller's filters and the timers */
static void rc_build_scenario(const rc_params *p, rc_model *m) {
  /* scenario */
  rc_pwl_from_signal(&p->w_cc, &m->w_cc);
  rc_pwl_from_signal(&p->w_oc, &m->w_oc);
  m->w_oc_trace = p->w_oc.n >= 2;
  m->z = rc_wrap_z(m, rc_si(RC_P_z, p->z));

  /* controller */
  m->v_alpha = m->ctrl_dt / (p->tau_v + m->ctrl_dt);
  m->n_slope = (int)lround(p->t_slope / m->ctrl_dt);
  if (m->n_slope < 1) m->n_slope = 1;

  /* timers: the step at which a time rule first holds */
  m->n_max = rc_steps(p->t_max, m->dt, true);
  m->n_block = rc_steps(p->t_block, m->dt, false); /* "longer than": floor */
  m->n_request = rc_steps(p->t_cmd, m->ctrl_dt, true);
  m->n_wait_end = rc_steps(p->t_cmd + p->t_wait_max, m->ctrl_dt, true);
  m->n_ramp = rc_steps(p->t_ramp, m->ctrl_dt, true);
  m->n_trig = rc_steps(p->t_trig, m->ctrl_dt, true);

  /* outcome: every failure outcome, as built (a study sets its own) */
  m->failure_set = 0u;
}

/* the derived constants of p into m, whose SI rows are p's already; every
 * derived field is written (the lists and signals only where they differ) */
static rc_status rc_build_derived(const rc_params *p, rc_model *m, rc_diag *diag) {
  rc_status st = rc_build_actuator(p, m, diag);
  if (st != RC_OK) return st;
  rc_build_mechanics(p, m);
  rc_build_scenario(p, m);
  return RC_OK;
}

rc_status rc_model_build(const rc_params *p, rc_model *m, rc_diag *diag) {
  memset(m, 0, sizeof *m);

  /* the plain parameters, in SI, from the table */
#define RC_COPY_(type, sec, key, field, unit, def, lo, hi, flags, help, model) \
  RC_COPY_##model(type, field, unit)
  RC_PARAM_TABLE(RC_COPY_)
#undef RC_COPY_

  return rc_build_derived(p, m, diag);
}

/* ---- the per-sample build from a compiled base ---- */

rc_status rc_model_base_init(rc_model_base *b, const rc_params *p, rc_diag *diag) {
  b->p = *p;
  return rc_model_build(&b->p, &b->m, diag);
}

/* a row marked SI: the base's SI value when p holds the base's value bit for
 * bit (the conversion of the same bits is the same bits), else converted; the
 * rows come from the table, so a new SI row is covered without a list here */
#define RC_REUSE_SI(type, field, unit) RC_REUSE_SI_##type(field, unit)
#define RC_REUSE_NO(type, field, unit)
#define RC_REUSE_SI_REAL(field, unit)                                             \
  m->field = memcmp(&p->field, &b->p.field, sizeof p->field) == 0 ? b->m.field \
                                                                  : rc_units_to_si(p->field, unit);
#define RC_REUSE_SI_INT(field, unit) RC_COPY_SI_PLAIN_(field)
#define RC_REUSE_SI_BOOL(field, unit) RC_COPY_SI_PLAIN_(field)
#define RC_REUSE_SI_GEAR(field, unit) RC_COPY_SI_PLAIN_(field)
#define RC_REUSE_SI_ENUM_COMMAND(field, unit) RC_COPY_SI_PLAIN_(field)
#define RC_REUSE_SI_ENUM_MODE(field, unit) RC_COPY_SI_PLAIN_(field)
#define RC_REUSE_SI_ENUM_START(field, unit) RC_COPY_SI_PLAIN_(field)

rc_status rc_model_rebuild(const rc_model_base *b, const rc_params *p, rc_model *m,
                           rc_diag *diag) {
#define RC_REUSE_(type, sec, key, field, unit, def, lo, hi, flags, help, model) \
  RC_REUSE_##model(type, field, unit)
  RC_PARAM_TABLE(RC_REUSE_)
#undef RC_REUSE_
  return rc_build_derived(p, m, diag);
}
