# report/report.cmake - railcal report and railcal plot: the HTML report of a
# sweep or tuning run and the trace plots (gnuplot at run time, no build
# dependency). Above optimize/: it reads what batch and tune wrote.
add_library(rc_report STATIC
  report/rc_report.c
  report/rc_report_data.c
  report/rc_report_summary.c
  report/rc_report_plots.c
  report/rc_report_html.c
  report/rc_report_page.c
  report/rc_report_tune.c
  report/rc_report_tune_plots.c
  report/rc_report_tune_html.c
  report/rc_report_sobol.c
  report/rc_trace_plot.c
  report/rc_plot.c
  report/rc_html.c)
target_include_directories(rc_report PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rc_report PUBLIC rc_optimize rc_batch rc_results rc_core rc_params
                      PkgConfig::SQLITE PkgConfig::GSL ${MATH_LIB})
