# results: the SQLite store and CSV export (temporary databases from mkdtemp)
rc_add_test(results store rc_results)
rc_add_test(results json rc_results)
rc_add_test(results merge rc_results)
