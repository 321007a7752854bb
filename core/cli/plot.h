/* A small plotting module of the hda command: line plots with axes, ticks,
 * log scales and legends, and a to-scale drawing of a beam's layout, written
 * through cairo as SVG or PNG according to the file's extension. */
#ifndef HDA_CLI_PLOT_H
#define HDA_CLI_PLOT_H

#include <stdio.h>
#include "hda/config.h"
#include "hda/error.h"
#include "hda/master.h"

#define PLOT_MAX_CURVES 16
#define PLOT_MAX_BANDS 32

/* Every data curve, and nothing else, is stroked at this width; the SVG
 * cairo writes has no ids, so tests count curves by it. */
#define PLOT_CURVE_WIDTH 1.75
/* Every patch rectangle of a layout drawing, and nothing else, is outlined
 * at this width, for the same reason. */
#define PLOT_PATCH_WIDTH 1.25

/* Colours of the plots' palette (colour-blind safe, Okabe-Ito order), for
 * plot_curve.color; PLOT_GREY and PLOT_BLACK for reference curves. */
enum {
    PLOT_BLUE = 0,
    PLOT_VERMILLION,
    PLOT_GREEN,
    PLOT_PURPLE,
    PLOT_ORANGE,
    PLOT_SKY,
    PLOT_YELLOW,
    PLOT_NCOLOR_CYCLE,
    PLOT_GREY = PLOT_NCOLOR_CYCLE,
    PLOT_BLACK,
    PLOT_NCOLOR
};

typedef struct plot_axis {
    char label[96];   /* the quantity and its unit, e.g. "frequency [Hz]" */
    int log;          /* logarithmic scale (positive data only) */
    double lo, hi;    /* range; lo >= hi means "from the data, rounded to ticks" */
    int ncat;         /* > 0: a categorical axis, x = 1..ncat labelled cat[0..ncat-1] */
    const char *const *cat;
} plot_axis;

typedef struct plot_curve {
    const double *x, *y; /* n points, borrowed; a non-finite y (or y <= 0 on a
                            log axis) breaks the line there */
    int n;
    char label[96];      /* legend text */
    int color;           /* PLOT_BLUE ... PLOT_BLACK */
    int dashed;
    int right;           /* drawn against the right-hand axis y2 */
    int markers;         /* a dot at each point as well (filled, never stroked);
                            PLOT_MARKERS_ONLY: small dots and no line */
} plot_curve;

/* plot_curve.markers for dense samples drawn as they are (a measured FRF):
 * no line joins them, so they are no curve to the tests that count curves. */
#define PLOT_MARKERS_ONLY 2

/* A shaded span of the abscissa behind the curves (patches on the beam). */
typedef struct plot_band {
    double x0, x1;
} plot_band;

typedef struct plot_line {
    char title[160];
    plot_axis x, y, y2;  /* y2 is drawn only when a curve uses it */
    int ncurve;
    plot_curve curve[PLOT_MAX_CURVES];
    int nband;
    plot_band band[PLOT_MAX_BANDS];
} plot_line;

/* Writes the line plot p to file (.svg or .png), width x height pixels
 * (points for SVG).  The legend goes into the corner of the plot area that
 * no curve crosses, or below the plot when every corner is crossed.
 * Returns HDA_OK, HDA_EINPUT for an unknown extension, HDA_ENUMERIC for a
 * file that cannot be written or an axis with no finite data. */
int plot_line_write(const plot_line *p, const char *file, int width, int height);

/* One patch of a layout drawing. */
typedef struct plot_patch {
    double x0, x1;       /* m from the left end */
    int top, bottom;     /* faces it covers (an active pair covers both) */
    char method[32];     /* first label line, and the legend's entry */
    int color;           /* palette colour of its method (plot_method_color) */
    char note[64];       /* optional, appended to the first line ("mode 2") */
} plot_patch;

typedef struct plot_layout {
    char title[160];
    double length;       /* m */
    hda_bc bc[2];
    int npatch;
    const plot_patch *patch;
} plot_layout;

/* Writes the beam of l drawn to scale along its length (thickness
 * exaggerated, said in the caption), each patch a rectangle on its face in
 * its method's colour, labelled with method and span in mm, to file (.svg
 * or .png).  Returns as plot_line_write(). */
int plot_layout_write(const plot_layout *l, const char *file, int width, int height);

/* plot_line_write() and plot_layout_write() as an SVG document written to
 * out instead of a file (the HTML report inlines its plots). */
int plot_line_svg(const plot_line *p, FILE *out, int width, int height);
int plot_layout_svg(const plot_layout *l, FILE *out, int width, int height);

/* Releases the caches cairo and fontconfig keep between plots, so that
 * leak checkers see a clean exit; call once no more plots will be drawn
 * (a later plot starts them afresh). */
void plot_cleanup(void);

/* The palette colour of the k-th (0-based) loaded method: the loader's
 * order (file names, sorted) gives each method its colour, so a layout's
 * colours name no method.  Grey and black stay the bare beam's and the
 * text's. */
static inline int plot_method_color(int k) { return k < 0 ? PLOT_BLACK : k % PLOT_NCOLOR_CYCLE; }

/* Writes the master curve of fit to file (.svg or .png, 960 x 600): G' (left
 * axis) and eta (right axis, dashed) against reduced frequency f a_T, both
 * log, over the fit's range (hda_master_fit_range), with the n points p as
 * dots in one colour per temperature (at most 7 temperatures).  Returns as
 * plot_line_write(), or HDA_EINPUT for more temperatures or a point the fit
 * cannot shift (hda_master_fit_log_shift). */
int cli_plot_master(const hda_master_fit *fit, const hda_modulus_point *p, int n,
                    const char *file);

#endif
