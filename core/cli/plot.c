/* Line plots and beam layout drawings through cairo, to SVG or PNG files:
 * the axes, ticks, legends and text layout the hda command's figures share. */
#include <cairo-svg.h>
#include <cairo.h>
#include <fontconfig/fontconfig.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include "plot.h"

#define FONT "DejaVu Sans"
#define FS_TICK 12.0
#define FS_LABEL 13.5
#define FS_TITLE 15.0
#define FS_LEGEND 12.5
#define PAD 8.0
#define MAX_TICKS 160 /* 12 decades of 1..9 */

/* ---- Colours ----------------------------------------------------------- */

static const double palette[PLOT_NCOLOR][3] = {
    {0.000, 0.447, 0.698}, /* blue */
    {0.835, 0.369, 0.000}, /* vermillion */
    {0.000, 0.620, 0.451}, /* bluish green */
    {0.800, 0.475, 0.655}, /* reddish purple */
    {0.902, 0.624, 0.000}, /* orange */
    {0.337, 0.706, 0.914}, /* sky blue */
    {0.800, 0.720, 0.100}, /* a darkened yellow: pure yellow vanishes on white */
    {0.450, 0.450, 0.450}, /* grey */
    {0.000, 0.000, 0.000}, /* black */
};

static void set_color(cairo_t *cr, int c, double alpha)
{
    if (c < 0 || c >= PLOT_NCOLOR)
        c = PLOT_BLACK;
    cairo_set_source_rgba(cr, palette[c][0], palette[c][1], palette[c][2], alpha);
}

void plot_cleanup(void)
{
    /* cairo's font caches hold fontconfig patterns: release them first. */
    cairo_debug_reset_static_data();
    FcFini();
}

/* ---- Surfaces ---------------------------------------------------------- */

typedef struct canvas {
    cairo_surface_t *surface;
    cairo_t *cr;
    int png;
    const char *file;   /* the file written, or "the report" for a stream */
} canvas;

/* cairo's write function of an SVG drawn into a stream. */
static cairo_status_t stream_write(void *closure, const unsigned char *data, unsigned int len)
{
    return fwrite(data, 1, len, closure) == len ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

/* Opens a surface for file by its extension (an SVG into stream when stream
 * is not NULL) and paints it white.  Returns HDA_OK, HDA_EINPUT for another
 * extension or size, or HDA_ENUMERIC for a surface cairo cannot open. */
static int canvas_open(canvas *c, const char *file, FILE *stream, int width, int height)
{
    memset(c, 0, sizeof *c);
    c->file = stream ? "the report" : file;
    const char *dot = stream ? ".svg" : strrchr(file, '.');
    if (dot && !strcasecmp(dot, ".png"))
        c->png = 1;
    else if (!dot || strcasecmp(dot, ".svg"))
        return hda_error(HDA_EINPUT, "cannot plot to %s: the file name must end in .svg or .png",
                         file);
    if (width < 200 || height < 150 || width > 10000 || height > 10000)
        return hda_error(HDA_EINPUT, "a plot of %d x %d pixels is outside 200 x 150 to "
                         "10000 x 10000", width, height);
    if (c->png)
        c->surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
    else if (stream)
        c->surface = cairo_svg_surface_create_for_stream(stream_write, stream, width, height);
    else
        c->surface = cairo_svg_surface_create(file, width, height);
    cairo_status_t st = cairo_surface_status(c->surface);
    if (st != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(c->surface);
        c->surface = NULL;
        /* The directory was checked before the computation: an I/O failure. */
        return hda_error(HDA_ENUMERIC, "cannot write %s: %s", c->file,
                         cairo_status_to_string(st));
    }
    c->cr = cairo_create(c->surface);
    cairo_set_source_rgb(c->cr, 1, 1, 1);
    cairo_paint(c->cr);
    cairo_select_font_face(c->cr, FONT, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_line_join(c->cr, CAIRO_LINE_JOIN_ROUND);
    return HDA_OK;
}

/* Finishes the drawing and writes the file (cairo writes an SVG when the
 * surface finishes, a PNG on request).  Returns HDA_OK or HDA_ENUMERIC (a
 * write that failed) naming the file and cairo's reason. */
static int canvas_close(canvas *c)
{
    cairo_status_t st = cairo_status(c->cr);
    cairo_destroy(c->cr);
    if (st == CAIRO_STATUS_SUCCESS && c->png)
        st = cairo_surface_write_to_png(c->surface, c->file);
    cairo_surface_finish(c->surface);
    if (st == CAIRO_STATUS_SUCCESS)
        st = cairo_surface_status(c->surface);
    cairo_surface_destroy(c->surface);
    if (st != CAIRO_STATUS_SUCCESS)
        return hda_error(HDA_ENUMERIC, "cannot write %s: %s", c->file, cairo_status_to_string(st));
    return HDA_OK;
}

/* ---- Text -------------------------------------------------------------- */

static void font(cairo_t *cr, double size, int bold)
{
    cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
}

static double text_width(cairo_t *cr, const char *s)
{
    cairo_text_extents_t te;
    cairo_text_extents(cr, s, &te);
    return te.x_advance;
}

/* Height used to place a line of text: the font's ascent, so that lines of
 * one size line up whatever their letters. */
static double text_height(cairo_t *cr)
{
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    return fe.ascent;
}

/* Draws s with its anchor point at (x, y): ax 0/0.5/1 puts x at the left,
 * centre or right; ay 0/0.5/1 puts y at the top, middle or baseline. */
static void text_at(cairo_t *cr, double x, double y, double ax, double ay, const char *s)
{
    const double w = text_width(cr, s), h = text_height(cr);
    cairo_move_to(cr, x - ax * w, y + (1 - ay) * h);
    cairo_show_text(cr, s);
}

/* ---- Ticks ------------------------------------------------------------- */

typedef struct tick {
    double v;
    int major;     /* labelled */
    int pow10;     /* the label is 10^exponent (exponent in text) */
    char text[24];
} tick;

/* Width of a tick label as drawn by tick_label(). */
static double tick_width(cairo_t *cr, const tick *t)
{
    if (!t->pow10)
        return text_width(cr, t->text);
    double w = text_width(cr, "10");
    cairo_set_font_size(cr, 0.72 * FS_TICK);
    w += text_width(cr, t->text) + 1;
    cairo_set_font_size(cr, FS_TICK);
    return w;
}

/* Draws a tick label anchored like text_at(); a power of ten gets a raised
 * small exponent, which reads better than 1e-06 and needs no special glyphs. */
static void tick_label(cairo_t *cr, double x, double y, double ax, double ay, const tick *t)
{
    if (!t->pow10) {
        text_at(cr, x, y, ax, ay, t->text);
        return;
    }
    const double w = tick_width(cr, t), h = text_height(cr);
    const double x0 = x - ax * w, base = y + (1 - ay) * h;
    cairo_move_to(cr, x0, base);
    cairo_show_text(cr, "10");
    const double w10 = text_width(cr, "10");
    cairo_set_font_size(cr, 0.72 * FS_TICK);
    cairo_move_to(cr, x0 + w10 + 1, base - 0.45 * h);
    cairo_show_text(cr, t->text);
    cairo_set_font_size(cr, FS_TICK);
}

/* A "nice" step (1, 2 or 5 times a power of ten) near raw. */
static double nice_step(double raw)
{
    const double mag = pow(10, floor(log10(raw)));
    const double f = raw / mag;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

/* Linear ticks over [lo, hi] at a nice step for about target intervals;
 * returns their count. */
static int ticks_linear(double lo, double hi, int target, tick *t)
{
    const double step = nice_step((hi - lo) / target);
    const int dec = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
    int n = 0;
    for (double k = ceil(lo / step - 1e-9); n < MAX_TICKS; k++) {
        double v = k * step;
        if (v > hi + 1e-9 * step)
            break;
        if (fabs(v) < 1e-9 * step)
            v = 0; /* no "-0" */
        t[n].v = v;
        t[n].major = 1;
        t[n].pow10 = 0;
        snprintf(t[n].text, sizeof t[n].text, "%.*f", dec, v);
        n++;
    }
    return n;
}

/* Logarithmic ticks over [lo, hi]: a labelled tick per decade (plain numbers
 * between 0.001 and 10000, powers of ten beyond) and minor ticks at 2..9;
 * over less than two decades 2 and 5 are labelled too.  Returns the count. */
static int ticks_log(double lo, double hi, tick *t)
{
    const int d0 = (int)floor(log10(lo) + 1e-9), d1 = (int)ceil(log10(hi) - 1e-9);
    const int few = d1 - d0 <= 2;
    const int plain = d0 >= -3 && d1 <= 4;
    int n = 0;
    for (int d = d0; d <= d1 && n < MAX_TICKS; d++)
        for (int k = 1; k <= 9 && n < MAX_TICKS; k++) {
            double v = k * pow(10, d);
            if (v < lo * (1 - 1e-9) || v > hi * (1 + 1e-9))
                continue;
            tick *tk = &t[n++];
            tk->v = v;
            tk->major = k == 1 || (few && (k == 2 || k == 5));
            tk->pow10 = 0;
            tk->text[0] = '\0';
            if (!tk->major)
                continue;
            if (plain)
                snprintf(tk->text, sizeof tk->text, "%.*f", d < 0 ? -d : 0, v);
            else if (k == 1) {
                tk->pow10 = 1;
                snprintf(tk->text, sizeof tk->text, "%d", d);
            } else
                snprintf(tk->text, sizeof tk->text, "%de%d", k, d);
        }
    return n;
}

/* A resolved axis: its range and ticks. */
typedef struct scale {
    double lo, hi;
    int log;
    int nt;
    tick t[MAX_TICKS];
} scale;

/* Rounds the data range [dmin, dmax] out to ticks (decades on a log axis)
 * unless the axis has its own range, and makes the ticks.  Returns HDA_OK or
 * HDA_ENUMERIC when there is no usable data. */
static int scale_make(const plot_axis *a, double dmin, double dmax, int target, scale *s)
{
    if (a->ncat > 0) {
        /* Categories sit at 1..ncat, each labelled with its name. */
        s->log = 0;
        s->lo = 0.5;
        s->hi = a->ncat + 0.5;
        s->nt = a->ncat < MAX_TICKS ? a->ncat : MAX_TICKS;
        for (int i = 0; i < s->nt; i++) {
            s->t[i] = (tick){.v = i + 1, .major = 1};
            snprintf(s->t[i].text, sizeof s->t[i].text, "%s", a->cat && a->cat[i] ? a->cat[i] : "");
        }
        return HDA_OK;
    }
    s->log = a->log;
    if (a->lo < a->hi) {
        s->lo = a->lo;
        s->hi = a->hi;
    } else {
        if (!(dmin <= dmax) || !isfinite(dmin) || !isfinite(dmax))
            return hda_error(HDA_ENUMERIC, "nothing finite to plot against \"%s\"", a->label);
        if (a->log) {
            /* A log axis over more than 12 decades shows round-off, not data. */
            dmin = fmax(dmin, dmax * 1e-12);
            s->lo = pow(10, floor(log10(dmin) + 1e-9));
            s->hi = pow(10, ceil(log10(dmax) - 1e-9));
            if (s->hi <= s->lo)
                s->hi = 10 * s->lo;
        } else {
            if (dmax - dmin <= 1e-12 * fmax(fabs(dmin), fabs(dmax))) {
                double d = dmin != 0 ? 0.1 * fabs(dmin) : 1;
                dmin -= d;
                dmax += d;
            }
            const double step = nice_step((dmax - dmin) / target);
            s->lo = floor(dmin / step + 1e-9) * step;
            s->hi = ceil(dmax / step - 1e-9) * step;
        }
    }
    s->nt = s->log ? ticks_log(s->lo, s->hi, s->t) : ticks_linear(s->lo, s->hi, target, s->t);
    return HDA_OK;
}

/* Position of v along a scale as a fraction of the axis (0 at lo). */
static double scale_frac(const scale *s, double v)
{
    if (s->log)
        return (log10(v) - log10(s->lo)) / (log10(s->hi) - log10(s->lo));
    return (v - s->lo) / (s->hi - s->lo);
}

/* ---- Line plots -------------------------------------------------------- */

typedef struct frame {
    double x0, y0, x1, y1; /* plot area in device units, y0 at the top */
} frame;

static double px_of(const frame *f, const scale *s, double v)
{
    return f->x0 + scale_frac(s, v) * (f->x1 - f->x0);
}

static double py_of(const frame *f, const scale *s, double v)
{
    return f->y1 - scale_frac(s, v) * (f->y1 - f->y0);
}

/* Whether (x, y) is a point a curve draws on scales sx, sy. */
static int usable(const scale *sx, const scale *sy, double x, double y)
{
    return isfinite(x) && isfinite(y) && (!sx->log || x > 0) && (!sy->log || y > 0);
}

/* Whether the segment (ax, ay)-(bx, by) meets the rectangle [x0, x1] x
 * [y0, y1] (Liang-Barsky clipping). */
static int segment_hits(double ax, double ay, double bx, double by, double x0, double y0,
                        double x1, double y1)
{
    const double dx = bx - ax, dy = by - ay;
    const double p[4] = {-dx, dx, -dy, dy};
    const double q[4] = {ax - x0, x1 - ax, ay - y0, y1 - ay};
    double t0 = 0, t1 = 1;
    for (int i = 0; i < 4; i++) {
        if (p[i] == 0) {
            if (q[i] < 0)
                return 0;
            continue;
        }
        const double r = q[i] / p[i];
        if (p[i] < 0)
            t0 = fmax(t0, r);
        else
            t1 = fmin(t1, r);
        if (t0 > t1)
            return 0;
    }
    return 1;
}

/* Keeps device coordinates of far-off-scale points within what every
 * renderer handles; the plot area clips them anyway. */
static double clampd(double v) { return fmax(-1e5, fmin(1e5, v)); }

typedef struct legend {
    double w, h, lh;  /* box size and line height */
    int below;        /* placed under the plot rather than inside it */
    int cols;         /* entries per row when below */
    double colw;
    double x, y;      /* top-left corner */
} legend;

#define SWATCH 30.0

/* Whether any curve passes through the box (x, y, w, h). */
static int legend_blocked(const plot_line *p, const frame *f, const scale *sx,
                          const scale *sy, const scale *sy2, double x, double y, double w,
                          double h)
{
    for (int c = 0; c < p->ncurve; c++) {
        const plot_curve *cv = &p->curve[c];
        const scale *s = cv->right ? sy2 : sy;
        int have = 0;
        double ax = 0, ay = 0;
        for (int i = 0; i < cv->n; i++) {
            if (!usable(sx, s, cv->x[i], cv->y[i])) {
                have = 0;
                continue;
            }
            double bx = clampd(px_of(f, sx, cv->x[i])), by = clampd(py_of(f, s, cv->y[i]));
            if (have ? segment_hits(ax, ay, bx, by, x, y, x + w, y + h)
                     : (bx >= x && bx <= x + w && by >= y && by <= y + h))
                return 1;
            ax = bx;
            ay = by;
            have = 1;
        }
    }
    return 0;
}

/* Range of the data of the curves on one axis (right selects y2). */
static void data_range(const plot_line *p, int axis, const plot_axis *xa, const plot_axis *ya,
                       double *lo, double *hi)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    for (int c = 0; c < p->ncurve; c++) {
        const plot_curve *cv = &p->curve[c];
        if (axis != 0 && cv->right != (axis == 2))
            continue;
        for (int i = 0; i < cv->n; i++) {
            double v = axis == 0 ? cv->x[i] : cv->y[i];
            double other = axis == 0 ? cv->y[i] : cv->x[i];
            const plot_axis *va = axis == 0 ? xa : ya;
            if (!isfinite(v) || !isfinite(other) || (va->log && v <= 0))
                continue;
            *lo = fmin(*lo, v);
            *hi = fmax(*hi, v);
        }
    }
}

static void draw_curve_path(cairo_t *cr, const plot_curve *cv, const frame *f, const scale *sx,
                            const scale *sy)
{
    int pen = 0;
    for (int i = 0; i < cv->n; i++) {
        if (!usable(sx, sy, cv->x[i], cv->y[i])) {
            pen = 0;
            continue;
        }
        double x = clampd(px_of(f, sx, cv->x[i])), y = clampd(py_of(f, sy, cv->y[i]));
        if (pen)
            cairo_line_to(cr, x, y);
        else
            cairo_move_to(cr, x, y);
        pen = 1;
    }
}

/* A filled dot at each drawable point of cv: sparse samples (a sweep's
 * points) show where they were computed, and a point between two missing
 * ones still shows.  Filled only, so no dot counts as a curve. */
static void draw_markers(cairo_t *cr, const plot_curve *cv, const frame *f, const scale *sx,
                         const scale *sy)
{
    const double radius = cv->markers == PLOT_MARKERS_ONLY ? 1.6 : 3.2;
    for (int i = 0; i < cv->n; i++) {
        if (!usable(sx, sy, cv->x[i], cv->y[i]))
            continue;
        cairo_new_sub_path(cr);
        cairo_arc(cr, clampd(px_of(f, sx, cv->x[i])), clampd(py_of(f, sy, cv->y[i])), radius,
                  0, 2 * M_PI);
    }
    cairo_fill(cr);
}

static void set_dash(cairo_t *cr, int dashed)
{
    static const double dash[2] = {7, 4};
    cairo_set_dash(cr, dash, dashed ? 2 : 0, 0);
}

/* Draws the legend's entries from its top-left corner. */
static void draw_legend(cairo_t *cr, const plot_line *p, const legend *lg)
{
    font(cr, FS_LEGEND, 0);
    cairo_rectangle(cr, lg->x, lg->y, lg->w, lg->h);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.92);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
    cairo_set_line_width(cr, 0.8);
    cairo_stroke(cr);
    for (int c = 0; c < p->ncurve; c++) {
        const int row = lg->below ? c / lg->cols : c, col = lg->below ? c % lg->cols : 0;
        const double x = lg->x + PAD + col * lg->colw;
        const double y = lg->y + PAD / 2 + (row + 0.5) * lg->lh;
        set_color(cr, p->curve[c].color, 1);
        /* Swatches are thicker than curves so tests counting curves by
         * their stroke width never count a swatch. */
        cairo_set_line_width(cr, 2.5);
        set_dash(cr, p->curve[c].dashed);
        if (p->curve[c].markers == PLOT_MARKERS_ONLY) {
            for (int d = 0; d < 4; d++) {
                cairo_new_sub_path(cr);
                cairo_arc(cr, x + d * (SWATCH - 6) / 3.0, y, 1.6, 0, 2 * M_PI);
            }
            cairo_fill(cr);
        } else {
            cairo_move_to(cr, x, y);
            cairo_line_to(cr, x + SWATCH - 6, y);
            cairo_stroke(cr);
        }
        set_dash(cr, 0);
        if (p->curve[c].markers == 1) {
            cairo_arc(cr, x + 0.5 * (SWATCH - 6), y, 3.2, 0, 2 * M_PI);
            cairo_fill(cr);
        }
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        text_at(cr, x + SWATCH, y, 0, 0.5, p->curve[c].label);
    }
}

/* plot_line_write() into file, or as SVG into stream when it is not NULL. */
static int line_draw(const plot_line *p, const char *file, FILE *stream, int width, int height)
{
    if (p->ncurve < 1 || p->ncurve > PLOT_MAX_CURVES)
        return hda_error(HDA_EINPUT, "a plot needs 1 to %d curves, got %d", PLOT_MAX_CURVES,
                         p->ncurve);
    int has_y2 = 0;
    for (int c = 0; c < p->ncurve; c++)
        has_y2 |= p->curve[c].right;
    scale *sc = calloc(3, sizeof *sc);
    if (!sc)
        return hda_error(HDA_ENOMEM, "out of memory plotting");
    scale *sx = &sc[0], *sy = &sc[1], *sy2 = &sc[2];
    double lo, hi;
    int rc;
    data_range(p, 0, &p->x, &p->x, &lo, &hi);
    if (!(rc = scale_make(&p->x, lo, hi, 7, sx))) {
        data_range(p, 1, &p->x, &p->y, &lo, &hi);
        rc = scale_make(&p->y, lo, hi, 6, sy);
    }
    if (!rc && has_y2) {
        data_range(p, 2, &p->x, &p->y2, &lo, &hi);
        rc = scale_make(&p->y2, lo, hi, 6, sy2);
    }
    canvas cv;
    if (rc || (rc = canvas_open(&cv, file, stream, width, height))) {
        free(sc);
        return rc;
    }
    cairo_t *cr = cv.cr;

    /* Margins from what goes into them. */
    font(cr, FS_TICK, 0);
    const double th = text_height(cr);
    double wy = 0, wy2 = 0;
    for (int i = 0; i < sy->nt; i++)
        if (sy->t[i].major)
            wy = fmax(wy, tick_width(cr, &sy->t[i]));
    for (int i = 0; has_y2 && i < sy2->nt; i++)
        if (sy2->t[i].major)
            wy2 = fmax(wy2, tick_width(cr, &sy2->t[i]));
    font(cr, FS_LABEL, 0);
    const double lh = text_height(cr);
    font(cr, FS_TITLE, 1);
    const double tth = p->title[0] ? text_height(cr) + 2 * PAD : PAD;
    frame f = {PAD + lh + PAD + wy + 6 + PAD, tth + PAD,
               width - (has_y2 ? PAD + lh + PAD + wy2 + 6 + PAD : 3 * PAD),
               height - (PAD + th + 6 + PAD + lh + PAD)};

    /* The legend: inside, in the first corner no curve crosses, else below. */
    legend lg = {0};
    font(cr, FS_LEGEND, 0);
    lg.lh = 1.45 * text_height(cr);
    double wmax = 0;
    for (int c = 0; c < p->ncurve; c++)
        wmax = fmax(wmax, text_width(cr, p->curve[c].label));
    lg.w = 2 * PAD + SWATCH + wmax;
    lg.h = PAD + p->ncurve * lg.lh;
    const double inset = 6;
    const double cand[4][2] = {{f.x1 - inset - lg.w, f.y0 + inset},
                               {f.x0 + inset, f.y0 + inset},
                               {f.x1 - inset - lg.w, f.y1 - inset - lg.h},
                               {f.x0 + inset, f.y1 - inset - lg.h}};
    int placed = 0;
    for (int k = 0; k < 4 && !placed; k++) {
        if (cand[k][0] < f.x0 || cand[k][1] < f.y0)
            continue;
        if (!legend_blocked(p, &f, sx, sy, sy2, cand[k][0], cand[k][1], lg.w, lg.h)) {
            lg.x = cand[k][0];
            lg.y = cand[k][1];
            placed = 1;
        }
    }
    if (!placed) {
        lg.below = 1;
        lg.colw = SWATCH + wmax + 2 * PAD;
        lg.cols = (int)fmax(1, floor((width - 2 * PAD) / lg.colw));
        if (lg.cols > p->ncurve)
            lg.cols = p->ncurve;
        const int rows = (p->ncurve + lg.cols - 1) / lg.cols;
        lg.w = lg.cols * lg.colw + PAD;
        lg.h = PAD + rows * lg.lh;
        f.y1 -= lg.h + PAD;
        lg.x = 0.5 * (width - lg.w);
        lg.y = height - PAD - lg.h;
    }
    if (f.x1 - f.x0 < 60 || f.y1 - f.y0 < 60) {
        cairo_destroy(cr);
        cairo_surface_destroy(cv.surface);
        if (!stream)
            remove(file); /* an SVG surface has already created it */
        free(sc);
        return hda_error(HDA_EINPUT, "%d x %d pixels leave no room for the plot of %s", width,
                         height, cv.file);
    }

    /* Patch spans behind everything. */
    cairo_save(cr);
    cairo_rectangle(cr, f.x0, f.y0, f.x1 - f.x0, f.y1 - f.y0);
    cairo_clip(cr);
    cairo_set_source_rgb(cr, 0.93, 0.93, 0.93);
    for (int b = 0; b < p->nband; b++) {
        double a = px_of(&f, sx, p->band[b].x0), z = px_of(&f, sx, p->band[b].x1);
        cairo_rectangle(cr, a, f.y0, z - a, f.y1 - f.y0);
    }
    cairo_fill(cr);
    /* Grid at the labelled ticks. */
    cairo_set_source_rgb(cr, 0.86, 0.86, 0.86);
    cairo_set_line_width(cr, 0.6);
    for (int i = 0; i < sx->nt; i++)
        if (sx->t[i].major) {
            double x = px_of(&f, sx, sx->t[i].v);
            cairo_move_to(cr, x, f.y0);
            cairo_line_to(cr, x, f.y1);
        }
    for (int i = 0; i < sy->nt; i++)
        if (sy->t[i].major) {
            double y = py_of(&f, sy, sy->t[i].v);
            cairo_move_to(cr, f.x0, y);
            cairo_line_to(cr, f.x1, y);
        }
    cairo_stroke(cr);
    /* Curves, in order, so the last given lies on top. */
    cairo_set_line_width(cr, PLOT_CURVE_WIDTH);
    for (int c = 0; c < p->ncurve; c++) {
        const plot_curve *k = &p->curve[c];
        set_color(cr, k->color, 1);
        set_dash(cr, k->dashed);
        if (k->markers != PLOT_MARKERS_ONLY) {
            draw_curve_path(cr, k, &f, sx, k->right ? sy2 : sy);
            cairo_stroke(cr);
        }
        if (k->markers)
            draw_markers(cr, k, &f, sx, k->right ? sy2 : sy);
    }
    set_dash(cr, 0);
    cairo_restore(cr);

    /* Frame, ticks and their labels. */
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, f.x0, f.y0, f.x1 - f.x0, f.y1 - f.y0);
    cairo_stroke(cr);
    font(cr, FS_TICK, 0);
    for (int i = 0; i < sx->nt; i++) {
        double x = px_of(&f, sx, sx->t[i].v), len = sx->t[i].major ? 6 : 3;
        cairo_move_to(cr, x, f.y1);
        cairo_line_to(cr, x, f.y1 - len);
        cairo_stroke(cr);
        if (sx->t[i].major)
            tick_label(cr, x, f.y1 + 5, 0.5, 0, &sx->t[i]);
    }
    for (int i = 0; i < sy->nt; i++) {
        double y = py_of(&f, sy, sy->t[i].v), len = sy->t[i].major ? 6 : 3;
        cairo_move_to(cr, f.x0, y);
        cairo_line_to(cr, f.x0 + len, y);
        cairo_stroke(cr);
        if (sy->t[i].major)
            tick_label(cr, f.x0 - 5, y, 1, 0.5, &sy->t[i]);
    }
    for (int i = 0; has_y2 && i < sy2->nt; i++) {
        double y = py_of(&f, sy2, sy2->t[i].v), len = sy2->t[i].major ? 6 : 3;
        cairo_move_to(cr, f.x1, y);
        cairo_line_to(cr, f.x1 - len, y);
        cairo_stroke(cr);
        if (sy2->t[i].major)
            tick_label(cr, f.x1 + 5, y, 0, 0.5, &sy2->t[i]);
    }

    /* Axis labels and title. */
    font(cr, FS_LABEL, 0);
    text_at(cr, 0.5 * (f.x0 + f.x1), f.y1 + 5 + th + 6 + 2, 0.5, 0, p->x.label);
    cairo_save(cr);
    cairo_translate(cr, PAD, 0.5 * (f.y0 + f.y1));
    cairo_rotate(cr, -M_PI / 2);
    text_at(cr, 0, 0, 0.5, 0, p->y.label);
    cairo_restore(cr);
    if (has_y2) {
        cairo_save(cr);
        cairo_translate(cr, width - PAD, 0.5 * (f.y0 + f.y1));
        cairo_rotate(cr, M_PI / 2);
        text_at(cr, 0, 0, 0.5, 0, p->y2.label);
        cairo_restore(cr);
    }
    if (p->title[0]) {
        font(cr, FS_TITLE, 1);
        text_at(cr, 0.5 * (f.x0 + f.x1), PAD, 0.5, 0, p->title);
    }
    draw_legend(cr, p, &lg);
    free(sc);
    return canvas_close(&cv);
}

/* ---- Layout drawings --------------------------------------------------- */

/* A ruler: a horizontal line from x0 to x1 at y with ticks over [0, vmax]
 * labelled below (down) or above, and a caption at its right end. */
static void ruler(cairo_t *cr, double x0, double x1, double y, double vmax, int down,
                  const char *caption)
{
    tick *t = malloc(MAX_TICKS * sizeof *t);
    if (!t)
        return;
    const int nt = ticks_linear(0, vmax, 10, t);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_set_line_width(cr, 1.0);
    cairo_move_to(cr, x0, y);
    cairo_line_to(cr, x1, y);
    font(cr, FS_TICK, 0);
    for (int i = 0; i < nt; i++) {
        double x = x0 + t[i].v / vmax * (x1 - x0);
        cairo_move_to(cr, x, y);
        cairo_line_to(cr, x, y + (down ? 5 : -5));
        text_at(cr, x, y + (down ? 7 : -7), 0.5, down ? 0 : 1, t[i].text);
    }
    cairo_stroke(cr);
    font(cr, FS_LABEL, 0);
    text_at(cr, x1 + 22, y + (down ? 7 : -7), 0, down ? 0 : 1, caption);
    free(t);
}

/* Draws the support of one end at device x (side -1 left, +1 right) of a
 * beam whose mid-line is at y, h high in the drawing. */
static void support(cairo_t *cr, hda_bc bc, double x, double y, double h, int side)
{
    cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
    cairo_set_line_width(cr, 1.2);
    const double wall = h * 1.6;
    if (bc == HDA_BC_CLAMPED || bc == HDA_BC_SLIDING) {
        /* A wall with hatching behind it; a sliding end stands off the
         * wall on two rollers. */
        const double xw = bc == HDA_BC_SLIDING ? x + side * 9 : x;
        cairo_move_to(cr, xw, y - wall);
        cairo_line_to(cr, xw, y + wall);
        for (double yy = y - wall; yy < y + wall; yy += 7) {
            cairo_move_to(cr, xw, yy + 7);
            cairo_line_to(cr, xw + side * 8, yy);
        }
        cairo_stroke(cr);
        if (bc == HDA_BC_SLIDING) {
            cairo_new_sub_path(cr);
            cairo_arc(cr, x + side * 4.5, y - h * 0.5, 4, 0, 2 * M_PI);
            cairo_new_sub_path(cr);
            cairo_arc(cr, x + side * 4.5, y + h * 0.5, 4, 0, 2 * M_PI);
            cairo_stroke(cr);
        }
    } else if (bc == HDA_BC_PINNED || bc == HDA_BC_ROLLER) {
        /* A triangle on the ground; a roller's stands on two wheels, the
         * textbook sign that it does not hold the beam axially. */
        const double yb = y + 0.5 * h, tri = 12, r = 2.5;
        const double yg = yb + tri + (bc == HDA_BC_ROLLER ? 2 * r + 1 : 3);
        cairo_move_to(cr, x, yb);
        cairo_line_to(cr, x - tri * 0.6, yb + tri);
        cairo_line_to(cr, x + tri * 0.6, yb + tri);
        cairo_close_path(cr);
        if (bc == HDA_BC_ROLLER)
            for (int k = -1; k <= 1; k += 2) {
                cairo_new_sub_path(cr);
                cairo_arc(cr, x + k * tri * 0.35, yb + tri + r, r, 0, 2 * M_PI);
            }
        cairo_move_to(cr, x - tri, yg);
        cairo_line_to(cr, x + tri, yg);
        cairo_stroke(cr);
    }
}

typedef struct label_box {
    int patch;
    double cx, w;    /* centre and width in device units */
    int row;
} label_box;

/* Assigns rows to the labels of one face, greedily left to right: each
 * label takes the lowest row where it clears its left neighbours.  Returns
 * the number of rows used. */
static int assign_rows(label_box *b, int n)
{
    /* Sort by centre (insertion sort: a handful of patches). */
    for (int i = 1; i < n; i++) {
        label_box k = b[i];
        int j = i;
        while (j > 0 && b[j - 1].cx > k.cx) {
            b[j] = b[j - 1];
            j--;
        }
        b[j] = k;
    }
    double right[64];
    int rows = 0;
    for (int i = 0; i < n; i++) {
        int r = 0;
        while (r < rows && right[r] > b[i].cx - 0.5 * b[i].w - 10)
            r++;
        if (r == rows) {
            if (rows == 64)
                r = rows - 1;
            else
                rows++;
        }
        right[r] = b[i].cx + 0.5 * b[i].w;
        b[i].row = r;
    }
    return rows;
}

/* plot_layout_write() into file, or as SVG into stream when it is not NULL. */
static int layout_draw(const plot_layout *l, const char *file, FILE *stream, int width,
                       int height)
{
    if (!(l->length > 0))
        return hda_error(HDA_EINPUT, "a layout needs a beam of positive length");
    canvas cv;
    int rc = canvas_open(&cv, file, stream, width, height);
    if (rc)
        return rc;
    cairo_t *cr = cv.cr;
    const int n = l->npatch;
    label_box *top = calloc((size_t)n + 1, sizeof *top), *bot = calloc((size_t)n + 1, sizeof *bot);
    if (!top || !bot) {
        free(top);
        free(bot);
        cairo_destroy(cr);
        cairo_surface_destroy(cv.surface);
        return hda_error(HDA_ENOMEM, "out of memory drawing the layout");
    }
    const double side = 70; /* room for supports and the rulers' captions */
    const double bx0 = side, bx1 = width - side - 40;
    const double sx = (bx1 - bx0) / l->length;

    /* Label sizes: two lines, method (and note) over the span in mm. */
    font(cr, FS_LEGEND, 0);
    const double line = 1.3 * text_height(cr);
    int ntop = 0, nbot = 0;
    char l1[128], l2[64];
    for (int i = 0; i < n; i++) {
        const plot_patch *pt = &l->patch[i];
        snprintf(l1, sizeof l1, "%s%s%s", pt->method, pt->note[0] ? ", " : "", pt->note);
        snprintf(l2, sizeof l2, "%.1f\u2013%.1f mm", 1e3 * pt->x0, 1e3 * pt->x1);
        const double w = fmax(text_width(cr, l1), text_width(cr, l2));
        const double cx = bx0 + sx * 0.5 * (pt->x0 + pt->x1);
        /* A patch on both faces is labelled once, above. */
        if (pt->top || !pt->bottom)
            top[ntop++] = (label_box){i, cx, w, 0};
        else
            bot[nbot++] = (label_box){i, cx, w, 0};
    }
    const int rt = assign_rows(top, ntop), rb = assign_rows(bot, nbot);

    /* Vertical stack: title, x/L ruler, top labels, beam with its patches,
     * bottom labels, mm ruler, caption and legend. */
    font(cr, FS_TITLE, 1);
    const double title_h = l->title[0] ? text_height(cr) + 2 * PAD : PAD;
    const double rowh = 2 * line + 10;
    /* Drawn thicknesses of beam and patch: thicker when there is room. */
    const double fixed = 30 + rt * rowh + rb * rowh + 30 + 40;
    const double grow = fmin(1.8, fmax(1, (height - title_h - fixed) / 200));
    const double hb = 20 * grow, hp = 14 * grow;
    /* The block from the x/L ruler to the caption, centred in what the
     * title leaves, with part of the spare room between rulers and beam. */
    const double block = fixed + 2 * hp + hb;
    const double spare = fmax(0, height - title_h - block);
    const double gap = fmin(60, 0.25 * spare);
    const double y_ruler_top = title_h + 0.5 * (spare - 2 * gap) + 24;
    const double y_beam = y_ruler_top + 14 + gap + rt * rowh + hp + 0.5 * hb;
    const double y_ruler_bot = y_beam + 0.5 * hb + hp + rb * rowh + 18 + gap;

    if (l->title[0]) {
        font(cr, FS_TITLE, 1);
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        text_at(cr, 0.5 * width, PAD, 0.5, 0, l->title);
    }
    ruler(cr, bx0, bx1, y_ruler_top, 1.0, 0, "x/L");
    /* The beam. */
    cairo_rectangle(cr, bx0, y_beam - 0.5 * hb, bx1 - bx0, hb);
    cairo_set_source_rgb(cr, 0.80, 0.80, 0.82);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    support(cr, l->bc[0], bx0, y_beam, hb, -1);
    support(cr, l->bc[1], bx1, y_beam, hb, +1);

    /* Patches on their faces. */
    for (int i = 0; i < n; i++) {
        const plot_patch *pt = &l->patch[i];
        const double a = bx0 + sx * pt->x0, w = sx * (pt->x1 - pt->x0);
        const int c = pt->color;
        for (int face = 0; face < 2; face++) {
            if (face == 0 ? !(pt->top || !pt->bottom) : !pt->bottom)
                continue;
            const double y = face == 0 ? y_beam - 0.5 * hb - hp : y_beam + 0.5 * hb;
            cairo_rectangle(cr, a, y, w, hp);
            set_color(cr, c, 0.85);
            cairo_fill_preserve(cr);
            cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
            cairo_set_line_width(cr, PLOT_PATCH_WIDTH);
            cairo_stroke(cr);
        }
    }

    /* Labels with leaders to their patches: every leader first, so that the
     * white ground under each label interrupts any leader running behind it. */
    for (int pass = 0; pass < 2; pass++)
        for (int face = 0; face < 2; face++) {
            const label_box *b = face == 0 ? top : bot;
            const int nb = face == 0 ? ntop : nbot;
            for (int i = 0; i < nb; i++) {
                const plot_patch *pt = &l->patch[b[i].patch];
                const double edge = face == 0 ? y_beam - 0.5 * hb - hp : y_beam + 0.5 * hb + hp;
                /* Rows stack away from the beam. */
                const double y_near = face == 0 ? edge - 6 - b[i].row * rowh
                                                : edge + 6 + b[i].row * rowh;
                const double y_text = face == 0 ? y_near - 2 * line : y_near + 2;
                const double cx = fmin(fmax(b[i].cx, 0.5 * b[i].w + 4), width - 0.5 * b[i].w - 4);
                if (pass == 0) {
                    cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
                    cairo_set_line_width(cr, 0.8);
                    cairo_move_to(cr, b[i].cx, edge);
                    cairo_line_to(cr, b[i].cx, y_near);
                    cairo_stroke(cr);
                    continue;
                }
                snprintf(l1, sizeof l1, "%s%s%s", pt->method, pt->note[0] ? ", " : "", pt->note);
                snprintf(l2, sizeof l2, "%.1f\u2013%.1f mm", 1e3 * pt->x0, 1e3 * pt->x1);
                cairo_rectangle(cr, cx - 0.5 * b[i].w - 2, y_text - 1, b[i].w + 4, 2 * line);
                cairo_set_source_rgb(cr, 1, 1, 1);
                cairo_fill(cr);
                font(cr, FS_LEGEND, 1);
                set_color(cr, pt->color, 1);
                text_at(cr, cx, y_text, 0.5, 0, l1);
                font(cr, FS_LEGEND, 0);
                cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
                text_at(cr, cx, y_text + line, 0.5, 0, l2);
            }
        }

    char cap[64];
    snprintf(cap, sizeof cap, "x [mm]");
    ruler(cr, bx0, bx1, y_ruler_bot, 1e3 * l->length, 1, cap);

    /* Caption, then a legend of the methods present. */
    font(cr, FS_TICK, 0);
    cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
    const double y_cap = y_ruler_bot + 28;
    char caption[160];
    snprintf(caption, sizeof caption, "to scale along the beam (%.1f mm, %s\u2013%s); "
             "thicknesses not to scale", 1e3 * l->length, hda_bc_name(l->bc[0]),
             hda_bc_name(l->bc[1]));
    text_at(cr, bx0, y_cap, 0, 0, caption);
    double lx = bx0 + text_width(cr, caption) + 24;
    font(cr, FS_LEGEND, 0);
    for (int i = 0; i < n; i++) {
        int seen = 0;
        for (int k = 0; k < i; k++)
            seen |= !strcmp(l->patch[k].method, l->patch[i].method);
        if (seen)
            continue;
        set_color(cr, l->patch[i].color, 0.85);
        cairo_rectangle(cr, lx, y_cap, 16, 11);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
        text_at(cr, lx + 21, y_cap + 5.5, 0, 0.5, l->patch[i].method);
        lx += 21 + text_width(cr, l->patch[i].method) + 18;
    }
    free(top);
    free(bot);
    return canvas_close(&cv);
}

/* ---- Master curve ------------------------------------------------------- */

#define MASTER_SAMPLES 201
#define MASTER_MAX_TEMPERATURES ((PLOT_MAX_CURVES - 2) / 2)

int cli_plot_master(const hda_master_fit *fit, const hda_modulus_point *p, int n,
                    const char *file)
{
    if (!fit || n < 0 || (n > 0 && !p))
        return hda_error(HDA_EINPUT, "plot: no master curve or points given");
    hda_master_params q;
    hda_master_fit_params(fit, &q);
    double t[MASTER_MAX_TEMPERATURES];
    int nt = 0, rc = HDA_OK;
    for (int i = 0; i < n; i++) {
        int k = 0;
        while (k < nt && fabs(p[i].temp_k - t[k]) > HDA_MASTER_SAME_TEMPERATURE_K)
            k++;
        if (k == nt) {
            if (nt == MASTER_MAX_TEMPERATURES)
                return hda_error(HDA_EINPUT, "plot: a master curve shows at most %d "
                                 "temperatures", MASTER_MAX_TEMPERATURES);
            t[nt++] = p[i].temp_k;
        }
    }
    /* The fit's samples, then each temperature's points as x, G', eta with
     * a gap (NaN) after each point, so that the dots stand alone. */
    double *buf = malloc(((size_t)3 * MASTER_SAMPLES + (size_t)6 * (size_t)n) * sizeof *buf);
    if (!buf)
        return hda_error(HDA_ENOMEM, "out of memory plotting a master curve");
    double *fx = buf, *fg = fx + MASTER_SAMPLES, *fe = fg + MASTER_SAMPLES;
    double *px = fe + MASTER_SAMPLES, *pg = px + 2 * n, *pe = pg + 2 * n;
    double lo, hi;
    hda_master_fit_range(fit, &lo, &hi);
    for (int i = 0; i < MASTER_SAMPLES && !rc; i++) {
        /* At T_ref a_T = 1, so the frequency is the reduced one; the ends
         * are nudged inside the range against rounding. */
        double complex g;
        double s = (1e-6 + i * (1 - 2e-6) / (MASTER_SAMPLES - 1));
        fx[i] = lo * pow(hi / lo, s);
        if (!(rc = hda_master_fit_modulus(fit, fx[i], q.t_ref_k, &g))) {
            fg[i] = creal(g);
            fe[i] = cimag(g) / creal(g);
        }
    }
    plot_line pl = {0};
    if (q.shifted)
        snprintf(pl.title, sizeof pl.title, "Master curve at %.4g \u00B0C (WLF C1 %.4g, C2 "
                 "%.4g K), %d points", q.t_ref_k - 273.15, q.c1, q.c2, n);
    else
        snprintf(pl.title, sizeof pl.title, "Master curve at %.4g \u00B0C (one temperature), "
                 "%d points", q.t_ref_k - 273.15, n);
    snprintf(pl.x.label, sizeof pl.x.label, "reduced frequency f a_T [Hz]");
    snprintf(pl.y.label, sizeof pl.y.label, "storage modulus G' [Pa]");
    snprintf(pl.y2.label, sizeof pl.y2.label, "loss factor \u03B7");
    pl.x.log = pl.y.log = pl.y2.log = 1;
    pl.curve[0] = (plot_curve){.x = fx, .y = fg, .n = MASTER_SAMPLES, .color = PLOT_BLACK,
                               .label = "G' fit"};
    pl.curve[1] = (plot_curve){.x = fx, .y = fe, .n = MASTER_SAMPLES, .color = PLOT_BLACK,
                               .dashed = 1, .right = 1, .label = "\u03B7 fit"};
    pl.ncurve = 2;
    int used = 0;
    for (int k = 0; k < nt && !rc; k++) {
        double *x = px + used, *g = pg + used, *e = pe + used;
        int m = 0;
        for (int i = 0; i < n; i++) {
            double la;
            if (fabs(p[i].temp_k - t[k]) > HDA_MASTER_SAME_TEMPERATURE_K)
                continue;
            if ((rc = hda_master_fit_log_shift(fit, p[i].temp_k, &la)))
                break;
            x[m] = x[m + 1] = p[i].f_hz * pow(10.0, la);
            g[m] = p[i].storage;
            e[m] = p[i].eta;
            g[m + 1] = e[m + 1] = NAN;
            m += 2;
        }
        used += m;
        plot_curve *c = &pl.curve[pl.ncurve];
        c[0] = (plot_curve){.x = x, .y = g, .n = m, .color = k % PLOT_NCOLOR_CYCLE, .markers = 1};
        snprintf(c[0].label, sizeof c[0].label, "G' at %.4g \u00B0C", t[k] - 273.15);
        c[1] = c[0];
        c[1].y = e;
        c[1].right = 1;
        snprintf(c[1].label, sizeof c[1].label, "\u03B7 at %.4g \u00B0C", t[k] - 273.15);
        pl.ncurve += 2;
    }
    if (!rc)
        rc = plot_line_write(&pl, file, 960, 600);
    free(buf);
    return rc;
}

int plot_line_write(const plot_line *p, const char *file, int width, int height)
{
    return line_draw(p, file, NULL, width, height);
}

int plot_line_svg(const plot_line *p, FILE *out, int width, int height)
{
    return line_draw(p, NULL, out, width, height);
}

int plot_layout_write(const plot_layout *l, const char *file, int width, int height)
{
    return layout_draw(l, file, NULL, width, height);
}

int plot_layout_svg(const plot_layout *l, FILE *out, int width, int height)
{
    return layout_draw(l, NULL, out, width, height);
}
