/* The hda command's side of plot.h: the plotter and cairo live in
 * lib/hda/hda-plot.so, loaded the first time a command draws, so that a
 * command that draws nothing does not load cairo's libraries (a third of
 * the command's start-up). */
#include <dlfcn.h>
#include <stdio.h>
#include <string.h>
#include "cli.h"
#include "plot.h"

/* The plotter's entry points, resolved once. */
static struct {
    void *so;
    int (*line_write)(const plot_line *, const char *, int, int);
    int (*layout_write)(const plot_layout *, const char *, int, int);
    int (*line_svg)(const plot_line *, FILE *, int, int);
    int (*layout_svg)(const plot_layout *, FILE *, int, int);
    void (*cleanup)(void);
    int (*master)(const hda_master_fit *, const hda_modulus_point *, int, const char *);
} plot;

/* Loads PREFIX/lib/hda/hda-plot.so, PREFIX the parent of the executable's
 * directory (HDA_PREFIX when the executable cannot be found), as the
 * plugins are found; HDA_OK, or HDA_EPLUGIN with the path and the loader's
 * reason. */
static int plot_load(void)
{
    if (plot.so)
        return HDA_OK;
    char dir[1024], path[1200];
    char *slash = cli_exe_dir(dir, sizeof dir) == HDA_OK ? strrchr(dir, '/') : NULL;
    if (slash) {
        *slash = '\0'; /* the executable's prefix: build for build/bin/hda */
        snprintf(path, sizeof path, "%s/lib/hda/hda-plot.so", dir);
    } else {
        snprintf(path, sizeof path, "%s/lib/hda/hda-plot.so", HDA_PREFIX);
    }
    void *so = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!so)
        return hda_error(HDA_EPLUGIN, "cannot load the plotter: %s", dlerror());
    /* Object and function pointers share a representation on every
     * platform with dlsym (POSIX); the cast goes through void *. */
#define RESOLVE(field, name) *(void **)&plot.field = dlsym(so, name)
    RESOLVE(line_write, "plot_line_write");
    RESOLVE(layout_write, "plot_layout_write");
    RESOLVE(line_svg, "plot_line_svg");
    RESOLVE(layout_svg, "plot_layout_svg");
    RESOLVE(cleanup, "plot_cleanup");
    RESOLVE(master, "cli_plot_master");
#undef RESOLVE
    if (!plot.line_write || !plot.layout_write || !plot.line_svg || !plot.layout_svg ||
        !plot.cleanup || !plot.master) {
        dlclose(so);
        return hda_error(HDA_EPLUGIN, "cannot load the plotter: %s lacks an entry point", path);
    }
    plot.so = so;
    return HDA_OK;
}

int plot_line_write(const plot_line *p, const char *file, int width, int height)
{
    int rc = plot_load();
    return rc ? rc : plot.line_write(p, file, width, height);
}

int plot_layout_write(const plot_layout *l, const char *file, int width, int height)
{
    int rc = plot_load();
    return rc ? rc : plot.layout_write(l, file, width, height);
}

int plot_line_svg(const plot_line *p, FILE *out, int width, int height)
{
    int rc = plot_load();
    return rc ? rc : plot.line_svg(p, out, width, height);
}

int plot_layout_svg(const plot_layout *l, FILE *out, int width, int height)
{
    int rc = plot_load();
    return rc ? rc : plot.layout_svg(l, out, width, height);
}

void plot_cleanup(void)
{
    if (plot.so)
        plot.cleanup(); /* nothing was drawn otherwise */
}

int cli_plot_master(const hda_master_fit *fit, const hda_modulus_point *p, int n,
                    const char *file)
{
    int rc = plot_load();
    return rc ? rc : plot.master(fit, p, n, file);
}
