/* rc_plot.h - plots drawn by gnuplot, each as four files in one directory:
 *
 *   NAME.dat  the plotted data (blocks separated by two blank lines, a comment
 *             line above each block naming its columns and units)
 *   NAME.gp   the gnuplot script; `gnuplot NAME.gp` run in the directory
 *             remakes both images, so an engineer can restyle and re-run it
 *   NAME.png  pngcairo
 *   NAME.svg  svg
 *
 * A plot is begun (the two text files opened and the script's terminal loop
 * written), the caller writes its data and the plot commands, and finishing it
 * runs gnuplot (fork/exec, no shell) in the directory and checks that both
 * images exist and are valid. No I/O of this kind ever happens in core/. */
#ifndef RC_PLOT_H
#define RC_PLOT_H

#include <limits.h>
#include <stdbool.h>
#include <stdio.h>

#include "core/rc_status.h"
#include "params/rc_params.h"

/* the message for a missing gnuplot */
#define RC_GNUPLOT_MISSING \
  "gnuplot not found: install the Debian package gnuplot-nox (scripts/setup.sh does)"

/* the environment variable that names the gnuplot executable (default: gnuplot on PATH) */
#define RC_GNUPLOT_ENV "RAILCAL_GNUPLOT"

/* the longest plot name (without extension) */
#define RC_PLOT_NAME_MAX 80

/* the most plots one report or trace plot writes */
#define RC_PLOT_LIST_MAX 24

/* the plots a call wrote, by name (NAME.png, .svg, .dat, .gp in the directory) */
typedef struct rc_plot_list {
  int n;
  char name[RC_PLOT_LIST_MAX][RC_PLOT_NAME_MAX + 1];
} rc_plot_list;

/* the colours of the outcomes and of up to eight overlaid series (hex "#rrggbb") */
extern const char *const rc_plot_colors[8];
const char *rc_plot_outcome_color(const char *outcome);

/* find gnuplot: $RAILCAL_GNUPLOT when set (a path, or a name looked up on PATH),
 * else gnuplot on PATH; the executable's path into path. false when none is found. */
bool rc_gnuplot_find(char *path, size_t size);

/* one plot being written */
typedef struct rc_plot {
  char dir[PATH_MAX];
  char name[RC_PLOT_NAME_MAX + 1];
  /* the script's file: NAME.gp, or NAME.new.gp (NAME.new2.gp ...) when DIR
   * holds a NAME.gp that someone changed since railcal wrote it (kept: the
   * user's restyling is never overwritten) */
  char script[RC_PLOT_NAME_MAX + 16];
  bool kept;         /* DIR/NAME.gp is someone's and was left alone */
  FILE *dat;         /* NAME.dat: the caller writes the data */
  FILE *gp;          /* NAME.gp: the caller writes the plot commands */
  int width, height; /* pixels of the PNG (the SVG has the same size) */
} rc_plot;

/* open dir/NAME.dat and dir/NAME.gp, write the script's header (what it shows,
 * how to re-run it) and the start of its loop over the png and svg terminals,
 * with a reset and the common style; `what` is one line for the comments */
rc_status rc_plot_begin(rc_plot *p, const char *dir, const char *name, int width, int height,
                        const char *what, rc_diag *diag);

/* close the loop and both files, run gnuplot on NAME.gp in the directory and check
 * NAME.png and NAME.svg; a failure names the script and carries gnuplot's stderr
 * (RC_ERR_INTERNAL), a missing gnuplot says which package to install */
rc_status rc_plot_finish(rc_plot *p, const char *gnuplot, rc_diag *diag);

/* close the files of a plot that is not finished (after an error); NULL-safe */
void rc_plot_abort(rc_plot *p);

/* ---- a directory shared by several runs ----
 * Every script railcal writes ends with a line "# railcal: fnv1a64 HASH" (the
 * hash of the bytes above it: the same plot gives the same script, byte for
 * byte): a script whose line is missing or whose bytes no longer match was
 * changed by someone (or is not railcal's) and is never overwritten or
 * removed. */

/* begin a run that writes plots (report, plot): the scripts it writes from now
 * on are its own for rc_plot_dir_tidy */
void rc_plot_run_begin(void);

/* 1: path is a script railcal wrote and nobody changed since; 0: someone's;
 * -1: no such file */
int rc_plot_script_ours(const char *path);

/* after a run's plots: remove the files (NAME.gp, .dat, .png, .svg) of every
 * plot an earlier run of railcal wrote into dir that this run did not write,
 * unless its script was changed (then they are kept and a note says so); a
 * note on err for each script kept or plot removed, prefixed by who ("railcal
 * report"); the count of plots removed */
int rc_plot_dir_tidy(const char *dir, const char *who, FILE *err);

/* the key below the plot, under the x axis label with room between them: gnuplot
 * grows the bottom margin by the key's rows itself, the extra height (1.5 lines)
 * keeps its first row off the x label (`set key below` alone puts them 0.6 px
 * apart, so that they print into each other) */
#define RC_GP_KEY_BELOW "  set key below center horizontal noopaque nobox height 1.5\n"

/* write s as a gnuplot double-quoted string (backslash, quote and line breaks escaped) */
void rc_gp_str(FILE *f, const char *s);

/* a file is a PNG: the 8-byte signature and an IHDR chunk with a non-zero size
 * (*w, *h may be NULL) */
bool rc_png_valid(const char *path, int *w, int *h);

/* a file is an SVG document: non-empty, an <svg element and its end tag */
bool rc_svg_valid(const char *path);

/* create the output directory dir (its last component only: its parent must
 * exist; an existing directory is used); RC_ERR_IO naming the path, or the
 * missing parent */
rc_status rc_mkdir_p(const char *dir, rc_diag *diag);

#endif
