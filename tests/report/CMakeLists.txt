# report: the HTML report of a sweep and of a tuning run, its page parts, plots,
# trace plots (temporary directories from mkdtemp; gnuplot at run time)
rc_add_test(report report rc_report rc_batch)
rc_add_test(report report_page rc_report)
rc_add_test(report html rc_report)
rc_add_test(report plot rc_report)
rc_add_test(report trace_plot rc_report)
rc_add_test(report report_tune rc_report)
rc_add_test(report report_sobol rc_report rc_batch)
