# report: the HTML report of a sweep and of a tuning run, plots, trace plots
rc_add_test(report report rc_report rc_batch)
