/* rc_model.h - the constant model of one preselection: every parameter in SI plus
 * the constants derived from them, built once and read-only afterwards.
 *
 * Like MuJoCo's mjModel, an rc_model is shared read-only by every run (and every
 * thread of a sweep); all mutable state lives in rc_data (core/rc_sim.h).
 *
 * Layering: core is the ground floor and includes nothing from params/ or above
 * (checked by the layering test in tests/CMakeLists.txt). The model is built
 * from a parameter set by params/rc_compile.c, like MuJoCo's compiler turns the
 * spec into mjModel: fields marked SI in params/rc_param_table.h are copied
 * there by the table itself, only the derived constants are written by hand. */
#ifndef RC_MODEL_H
#define RC_MODEL_H

#include <stdbool.h>

#include "core/rc_enums.h"
#include "core/rc_limits.h"
#include "core/rc_status.h"

/* a piecewise-linear signal of time in SI, or a constant (n == 1) */
typedef struct rc_pwl {
  int n;                    /* 1: constant v[0]; >= 2: table points */
  double t[RC_SIGNAL_MAX];  /* [s] */
  double v[RC_SIGNAL_MAX];  /* [SI unit of the signal] */
} rc_pwl;

typedef struct rc_model {
  /* solver */
  double dt;               /* plant step [s] */
  double t_max;            /* longest run after the command [s] */
  int trace_every;         /* trace decimation [steps] */
  int n_ctrl;              /* controller period [steps] */
  double ctrl_dt;          /* controller period, n_ctrl*dt [s] */

  /* actuator */
  double A_piston;         /* piston area [m^2] */
  double p_max;            /* line pressure limit [Pa] */
  double I_max;            /* current limit [A] */
  int n_table;             /* valve table points */
  double table_I[RC_LIST_MAX];  /* [A] */
  double table_p[RC_LIST_MAX];  /* [Pa] */
  double lag;              /* pressure lag factor per step, 1 - exp(-dt/tau_p), 1 without lag [-] */
  int n_dead;              /* valve dead time [steps] */

  /* sleeve and fork */
  double M;                /* m_fork + m_sleeve [kg] */
  double x_ring;           /* ring blocking position [m] */
  double x_ring_free;      /* ring unblocked [m] */
  double x_gear;           /* gear splines reached [m] */
  double x_in;             /* engaged [m] */
  double F_fric_c;         /* Coulomb sliding friction [N] */
  double c_visc;           /* viscous sliding friction [N s/m] */
  double F_slr;            /* fork self-locking resistance in P1 [N] */

  /* detent: F_BTL(x) = btl_k * (dL0 + y_max*min(x, x_ring)/x_ring) */
  double btl_k;            /* n_struts*k_spring*(mu_sl+tan theta)/(1+mu_sl tan theta) [N/m] */
  double btl_dL0;          /* L_spring0 - L_spring, spring compression in neutral [m] */
  double y_max;            /* detent radial travel over P1 [m] */

  /* cone */
  double cone_arm;         /* R_c/sin(alpha_c): T = mu*F_ax*cone_arm [m] */
  double hyd_k;            /* K_CC*4*pi*mu_oil*R_c^3*b: T_hyd = hyd_k*dw/h [N m s m] */
  double h0, h_min;        /* film thickness at neutral and at x_ring [m] */
  double stribeck_k;       /* mu_oil*4*pi*R_c*b*sin(alpha_c): S = stribeck_k*|dw|/F_ax [N s] */
  double mu_solid, mu_v;   /* cone friction at S <= S1 and S >= S2 [-] */
  double S1, S2;           /* Stribeck limits [-] */
  double F_res;            /* residual ring force once free [N] */

  /* chamfers */
  double tan_beta;         /* [-] */
  double c1;               /* cos(beta) - mu_ch*sin(beta) [-] */
  double c2;               /* sin(beta) + mu_ch*cos(beta) [-] */
  double index_k;          /* T_I = F*index_k: R_sl*(1 - mu_ch tan beta)/(mu_ch + tan beta) [m] */
  double R_sl;             /* chamfer radius [m] */
  double pitch;            /* spline pitch at R_sl [m] */
  double clearance;        /* spline clearance [m] */
  double delta_sync;       /* sync threshold [rad/s] */
  bool enforce_blocking;
  bool ring_turns_gear;
  bool fly_desync;

  /* target gear and drag */
  rc_gear current_gear, target_gear;
  double i_cg;             /* ratio of the engaged gear [-] */
  double i_tg;             /* ratio of the target gear [-] */
  double J_eq;             /* inertia turning with the target gear (4.16) [kg m^2] */
  double J_ring;           /* ring inertia [kg m^2] */
  double k_cd;             /* clutch drag: T_cd = k_cd*|w_cc - w_oc| [N m s] */
  double T_d0;             /* other drag, constant part [N m] */
  double c_d;              /* other drag, speed part [N m s] */

  /* scenario */
  rc_pwl w_cc;             /* closed-clutch speed [rad/s] */
  rc_pwl w_oc;             /* open-clutch speed: initial value (n == 1) or trace [rad/s] */
  bool w_oc_trace;         /* w_oc is a measured trace (n >= 2) */
  double t_cmd;            /* engagement request [s] */
  double z;                /* nominal spline alignment [m] (wrapped) */
  rc_command command;

  /* controller */
  rc_mode mode;
  rc_start start;
  double t_slope, t_lead, t_wait_max; /* speed_crossing [s] */
  double delta_cross;      /* speed_crossing [rad/s] */
  double sigma_x, q_x;     /* position sensor noise and resolution [m] */
  double tau_v;            /* rail speed filter [s] */
  double v_alpha;          /* ctrl_dt/(tau_v + ctrl_dt) [-] */
  int n_slope;             /* speed_crossing slope window [controller samples] */
  double single_Kp, single_Ki, dx_ref;   /* [A/m], [A/(m s)], [m] */
  double presync_Kp, presync_Ki, dx1;
  double I_sync0, I_sync, t_ramp;        /* [A], [A], [s] */
  double unblock_Kp, unblock_Ki, dx3;
  double index_Kp, index_Ki, dx4;
  double I_override, v_trig, t_trig;     /* [A], [m/s], [s] */
  double I_hold;                          /* [A] */
  double ret_Kp, ret_Ki;
  double delta_abort;      /* [rad/s] */

  /* outcome */
  double t_block;          /* [s] */
  unsigned failure_set;    /* the study's failure outcomes for the margin (SPEC 8.1),
                            * bits 1u << outcome; 0 (as built): every failure outcome */

  /* timers in whole steps, so that timing rules agree to the sample: a time T
   * counts n = the least whole number with n*h >= T (a T within 1e-9 of a
   * multiple of h counts as that multiple) */
  long n_max;              /* t_max [plant steps] */
  long n_block;            /* t_block, BLOCKOUT after more than n_block stalled steps [plant steps] */
  long n_request;          /* t_cmd [controller samples] */
  long n_wait_end;         /* t_cmd + t_wait_max [controller samples] */
  long n_ramp;             /* t_ramp [controller samples] */
  long n_trig;             /* t_trig [controller samples] */
} rc_model;

/* spline alignment wrapped into [-pitch/2, pitch/2) [m] */
double rc_wrap_z(const rc_model *m, double z);

/* value of a signal at time t (held constant outside the table) */
double rc_pwl_value(const rc_pwl *s, double t);

/* index i of the segment [t[i], t[i+1]] holding t, for t inside the table
 * (t[0] < t < t[n-1]): the one rc_pwl_value interpolates on */
int rc_pwl_segment(const rc_pwl *s, double t);

/* slope of a signal at time t (0 outside the table and for a constant) */
double rc_pwl_slope(const rc_pwl *s, double t);

#endif
