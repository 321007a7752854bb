/* Where the hda command finds its data and plugins, relative to its own
 * executable first, so a build tree works like an install prefix. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "cli.h"

/* Writes the running executable's directory (no trailing slash) into buf.
 * Returns HDA_OK, or HDA_EINPUT when /proc/self/exe cannot be read or the
 * path does not fit. */
int cli_exe_dir(char *buf, size_t len)
{
    if (len < 2)
        return hda_error(HDA_EINPUT, "no room for the hda executable's directory");
    ssize_t n = readlink("/proc/self/exe", buf, len - 1);
    if (n < 0)
        return hda_error(HDA_EINPUT, "cannot find the hda executable (/proc/self/exe: %s)",
                         strerror(errno));
    if ((size_t)n == len - 1)
        return hda_error(HDA_EINPUT, "the hda executable's path is longer than %zu characters",
                         len - 2);
    buf[n] = '\0';
    char *slash = strrchr(buf, '/');
    if (!slash)
        return hda_error(HDA_EINPUT, "the hda executable's path %s is not absolute", buf);
    /* Keep "/" for an executable in the root directory. */
    slash[slash == buf ? 1 : 0] = '\0';
    return HDA_OK;
}

/* The parent of the executable's directory ("/usr/local" for
 * /usr/local/bin/hda, "build" for build/bin/hda) into buf.
 * Returns 0, or -1 when the executable cannot be found; every caller has a
 * fallback, so the error cli_exe_dir() records is superseded by theirs. */
static int exe_prefix(char *buf, size_t len)
{
    if (cli_exe_dir(buf, len))
        return -1;
    char *slash = strrchr(buf, '/');
    if (slash == buf)
        slash[1] = '\0';
    else
        *slash = '\0';
    return 0;
}

/* Writes dir + "/" + rel into buf without doubling a slash; returns 0, or -1
 * when it does not fit. */
static int join(char *buf, size_t len, const char *dir, const char *rel)
{
    size_t n = strlen(dir);
    int sep = n > 0 && dir[n - 1] == '/' ? 0 : 1;
    int w = snprintf(buf, len, "%s%s%s", dir, sep ? "/" : "", rel);
    return w < 0 || (size_t)w >= len ? -1 : 0;
}

static int is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static int holds_materials(const char *dir)
{
    char file[1200];
    if (join(file, sizeof file, dir, "materials.yaml"))
        return 0;
    return access(file, R_OK) == 0;
}

/* Sets cli->datadir to HDA_DATADIR when set, else EXE/../share/hda when it
 * holds materials.yaml, else HDA_PREFIX/share/hda.  Returns HDA_OK, or
 * HDA_EINPUT naming where it looked. */
int cli_find_datadir(hda_cli *cli)
{
    const char *env = getenv("HDA_DATADIR");
    if (env && *env) {
        if (!holds_materials(env))
            return hda_error(HDA_EINPUT,
                             "HDA_DATADIR is %s, which holds no readable materials.yaml", env);
        if (strlen(env) >= sizeof cli->datadir)
            return hda_error(HDA_EINPUT, "HDA_DATADIR is longer than %zu characters",
                             sizeof cli->datadir - 1);
        snprintf(cli->datadir, sizeof cli->datadir, "%s", env);
        return HDA_OK;
    }
    char prefix[1024], beside[1024] = "";
    if (exe_prefix(prefix, sizeof prefix) == 0 &&
        join(beside, sizeof beside, prefix, "share/hda") == 0 && holds_materials(beside)) {
        snprintf(cli->datadir, sizeof cli->datadir, "%s", beside);
        return HDA_OK;
    }
    const char *installed = HDA_PREFIX "/share/hda";
    if (holds_materials(installed)) {
        snprintf(cli->datadir, sizeof cli->datadir, "%s", installed);
        return HDA_OK;
    }
    if (beside[0])
        return hda_error(HDA_EINPUT,
                         "cannot find hda's data files (materials.yaml) in %s or %s; "
                         "set HDA_DATADIR to the directory that holds them",
                         beside, installed);
    return hda_error(HDA_EINPUT,
                     "cannot find hda's data files (materials.yaml) in %s; "
                     "set HDA_DATADIR to the directory that holds them",
                     installed);
}

/* Appends dir to the colon list *out (length *len, capacity *cap) unless it
 * is empty or already there.  Returns 0, or -1 when out of memory. */
static int path_add(char **out, size_t *len, size_t *cap, const char *dir, size_t dlen)
{
    if (dlen == 0)
        return 0;
    for (const char *p = *out; p && *p;) {
        const char *end = strchr(p, ':');
        size_t n = end ? (size_t)(end - p) : strlen(p);
        if (n == dlen && memcmp(p, dir, n) == 0)
            return 0;
        p = end ? end + 1 : p + n;
    }
    size_t need = *len + (*len ? 1 : 0) + dlen + 1;
    if (need > *cap) {
        size_t ncap = need * 2;
        char *grown = realloc(*out, ncap);
        if (!grown)
            return -1;
        *out = grown;
        *cap = ncap;
    }
    if (*len)
        (*out)[(*len)++] = ':';
    memcpy(*out + *len, dir, dlen);
    *len += dlen;
    (*out)[*len] = '\0';
    return 0;
}

/* Returns the directories cli_load_plugins() searches, colon-separated and
 * without duplicates: --plugin-dir, HDA_PLUGIN_PATH, EXE/../lib/hda/plugins.
 * HDA_PREFIX/lib/hda/plugins stands in for the last only when the executable
 * cannot be found: an hda run from a build tree must not also pick up an
 * installed copy of the plugins, which may be of another version.  NULL when
 * out of memory; the caller frees. */
char *cli_plugin_path(const hda_cli *cli)
{
    char *out = NULL;
    size_t len = 0, cap = 0;
    int bad = 0;
    if (cli->plugin_dir)
        bad |= path_add(&out, &len, &cap, cli->plugin_dir, strlen(cli->plugin_dir));
    const char *env = getenv("HDA_PLUGIN_PATH");
    /* Each entry is added on its own so duplicates across sources drop out. */
    for (const char *p = env; p && *p;) {
        const char *end = strchr(p, ':');
        size_t n = end ? (size_t)(end - p) : strlen(p);
        bad |= path_add(&out, &len, &cap, p, n);
        p = end ? end + 1 : p + n;
    }
    char prefix[1024], dir[1200];
    if (exe_prefix(prefix, sizeof prefix) == 0 &&
        join(dir, sizeof dir, prefix, "lib/hda/plugins") == 0) {
        bad |= path_add(&out, &len, &cap, dir, strlen(dir));
    } else {
        const char *installed = HDA_PREFIX "/lib/hda/plugins";
        bad |= path_add(&out, &len, &cap, installed, strlen(installed));
    }
    if (bad) {
        free(out);
        hda_error(HDA_ENOMEM, "out of memory building the plugin search path");
        return NULL;
    }
    return out;
}

/* Loads --plugin FILE, then every directory of cli_plugin_path() into
 * cli->plugins.  What the user named for this run is strict: a --plugin FILE
 * that fails, or a --plugin-dir that is missing or that others can change,
 * stops the command.  A broken file in a directory only costs its own
 * method: it is a warning here, and an error (exit 4) in a command whose
 * config uses that method, or in `hda plugins`.  Returns HDA_OK, or the
 * failure's status (HDA_EPLUGIN, HDA_ENOMEM) with cli->plugins left empty. */
int cli_load_plugins(hda_cli *cli)
{
    int st = HDA_OK;
    if (cli->plugin_file)
        st = hda_plugins_load_file(&cli->plugins, cli->plugin_file);
    /* A directory the user named must exist; the default ones need not. */
    if (!st && cli->plugin_dir && !is_dir(cli->plugin_dir)) {
        struct stat sb;
        if (stat(cli->plugin_dir, &sb) == 0)
            st = hda_error(HDA_EPLUGIN, "plugin directory %s is not a directory",
                           cli->plugin_dir);
        else
            st = hda_error(HDA_EPLUGIN, "plugin directory %s does not exist", cli->plugin_dir);
    }
    if (!st) {
        char *path = cli_plugin_path(cli);
        st = path ? hda_plugins_load_dirs(&cli->plugins, path) : HDA_ENOMEM;
        free(path);
    }
    /* The directory itself refused (others can change it, it cannot be
     * read) is kept under its own name. */
    for (int i = 0; !st && cli->plugin_dir && i < cli->plugins.nbroken; i++)
        if (strcmp(cli->plugins.broken[i].file, cli->plugin_dir) == 0)
            st = hda_error(HDA_EPLUGIN, "%s", cli->plugins.broken[i].reason);
    if (st) {
        /* Leave an empty set behind, so the caller only reports the error. */
        hda_plugins_unload(&cli->plugins);
        return st;
    }
    for (int i = 0; i < cli->plugins.nbroken; i++)
        hda_warn("%s (not loaded)", cli->plugins.broken[i].reason);
    if (cli->verbose)
        for (int i = 0; i < cli->plugins.n; i++)
            fprintf(stderr, "hda: plugin %s %s from %s\n", cli->plugins.plugin[i].method->name,
                    cli->plugins.plugin[i].method->version, cli->plugins.plugin[i].file);
    return HDA_OK;
}

/* Prints "hda: <last error message>" on stderr and returns the exit status
 * for status (hda_exit_status()). */
int cli_fail(int status)
{
    const char *msg = hda_errmsg();
    cli_progress_clear();
    if (msg && *msg)
        fprintf(stderr, "hda: %s\n", msg);
    else
        fprintf(stderr, "hda: failed with status %d and no message\n", status);
    return hda_exit_status(status);
}
