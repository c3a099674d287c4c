/* rc_limits.h - fixed sizes of the model and run state (core allocates nothing,
 * so every table has a compile-time bound). */
#ifndef RC_LIMITS_H
#define RC_LIMITS_H

/* largest number of points in a list (the valve table) */
#define RC_LIST_MAX 32
/* largest number of points in a piecewise-linear signal */
#define RC_SIGNAL_MAX 2048
/* largest valve dead time [plant steps] */
#define RC_DEAD_MAX 8192
/* largest speed_crossing slope window, t_slope/ctrl_dt [controller samples] */
#define RC_SLOPE_WINDOW_MAX 4096

/* the standard normal quantile of 0.975: the half-width factor of every 95 %
 * interval (Wilson, normal, stratified) in the layers above */
#define RC_Z95 1.959963984540054

#endif
