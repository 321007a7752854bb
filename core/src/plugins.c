/* The plugin loader: opens damping-method shared objects, checks their table
 * against the ABI this hda speaks, and keeps them in a set found by name. */
#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "hda/error.h"
#include "hda/plugin.h"

/* The smallest table an ABI 1 plugin may hand us: the three strings after the
 * header.  Every slot from init on is optional, so a plugin built against an
 * older header of the same ABI, which knew fewer trailing slots, still loads. */
#define MIN_TABLE_SIZE offsetof(hda_method, init)

/* The part of a dlerror() text after the file name it usually repeats
 * ("FILE: invalid ELF header" -> "invalid ELF header").  Returns a pointer
 * into msg, which stays owned by the dynamic linker. */
static const char *dl_gist(const char *msg, const char *file)
{
    if (!msg)
        return "unknown dynamic linker error";
    size_t n = strlen(file);
    if (strncmp(msg, file, n) == 0 && msg[n] == ':' && msg[n + 1] == ' ')
        return msg + n + 2;
    /* dlopen() was handed "./file" when the caller wrote "file". */
    if (strncmp(msg, "./", 2) == 0 && strncmp(msg + 2, file, n) == 0 && msg[n + 2] == ':' &&
        msg[n + 3] == ' ')
        return msg + n + 4;
    return msg;
}

/* The file name after the last slash; points into path. */
static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* Opens file with dlopen().  A name without a slash would make dlopen()
 * search the library path instead of the current directory, so it is
 * prefixed with "./".  Returns the handle or NULL (dlerror() says why). */
static void *open_object(const char *file)
{
    if (strchr(file, '/'))
        return dlopen(file, RTLD_NOW | RTLD_LOCAL);
    size_t n = strlen(file) + 3;
    char *local = malloc(n);
    if (!local)
        return NULL;
    memcpy(local, "./", 2);
    memcpy(local + 2, file, n - 2);
    void *h = dlopen(local, RTLD_NOW | RTLD_LOCAL);
    free(local);
    return h;
}

/* Checks the table a plugin's entry returned.  Returns HDA_OK, or
 * HDA_EPLUGIN with a sentence naming file. */
static int check_table(const hda_method *m, const char *file)
{
    if (m->abi == 0 || m->abi < HDA_ABI_VERSION)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s was built for hda plugin ABI %u, this hda speaks ABI %d; "
                         "rebuild it against this hda's hda/plugin.h",
                         file, m->abi, HDA_ABI_VERSION);
    if (m->abi > HDA_ABI_VERSION)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s was built for hda plugin ABI %u, newer than ABI %d that "
                         "this hda speaks; upgrade hda or rebuild the plugin for ABI %d",
                         file, m->abi, HDA_ABI_VERSION, HDA_ABI_VERSION);
    if (m->size < MIN_TABLE_SIZE)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s has a short method table (%zu bytes, ABI %d needs at "
                         "least %zu); rebuild it against this hda's hda/plugin.h",
                         file, m->size, HDA_ABI_VERSION, (size_t)MIN_TABLE_SIZE);
    const char *missing[3];
    int nmissing = 0;
    if (!m->name || !*m->name)
        missing[nmissing++] = "name";
    if (!m->version || !*m->version)
        missing[nmissing++] = "version";
    if (!m->summary || !*m->summary)
        missing[nmissing++] = "summary";
    if (nmissing == 1)
        return hda_error(HDA_EPLUGIN, "plugin %s leaves its method table's %s empty", file,
                         missing[0]);
    if (nmissing == 2)
        return hda_error(HDA_EPLUGIN, "plugin %s leaves its method table's %s and %s empty",
                         file, missing[0], missing[1]);
    if (nmissing == 3)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s leaves its method table's name, version and summary empty",
                         file);
    return HDA_OK;
}

/* A full-size copy of the plugin's table with the slots its size does not
 * cover set to NULL, so the rest of hda may read every slot without an
 * offsetof check.  Returns NULL when out of memory; the caller frees. */
static hda_method *normalised_copy(const hda_method *m)
{
    hda_method *copy = calloc(1, sizeof *copy);
    if (!copy)
        return NULL;
    memcpy(copy, m, m->size < sizeof *copy ? m->size : sizeof *copy);
    return copy;
}

/* Loads file into set (zero-initialised before the first call).  Returns
 * HDA_OK, or HDA_EPLUGIN (HDA_ENOMEM) with one sentence naming file; on
 * failure the handle is closed and set is unchanged.  The set owns the
 * loaded plugin, including the full-size copy of its table that
 * set->plugin[i].method points to, until hda_plugins_unload(). */
int hda_plugins_load_file(hda_plugins *set, const char *file)
{
    if (!set || !file || !*file)
        return hda_error(HDA_EPLUGIN, "no plugin file given");
    struct stat st;
    if (stat(file, &st) != 0) {
        if (errno == ENOENT)
            return hda_error(HDA_EPLUGIN, "plugin %s does not exist", file);
        return hda_error(HDA_EPLUGIN, "plugin %s cannot be opened: %s", file, strerror(errno));
    }
    if (S_ISDIR(st.st_mode))
        return hda_error(HDA_EPLUGIN, "plugin %s is a directory, not a shared object", file);
    if (strlen(file) >= sizeof set->plugin[0].file)
        return hda_error(HDA_EPLUGIN, "plugin path %s is longer than %zu characters", file,
                         sizeof set->plugin[0].file - 1);

    dlerror();
    void *handle = open_object(file);
    if (!handle)
        return hda_error(HDA_EPLUGIN, "plugin %s is not a loadable shared object (%s)", file,
                         dl_gist(dlerror(), file));

    /* dlopen() hands back the same handle for a file that is already open
     * (same device and inode), so loading it twice is a no-op rather than a
     * clash of the method with itself. */
    for (int i = 0; i < set->n; i++) {
        if (set->plugin[i].handle == handle) {
            dlclose(handle);
            return HDA_OK;
        }
    }

    dlerror();
    void *sym = dlsym(handle, HDA_PLUGIN_ENTRY);
    if (!sym) {
        dlclose(handle);
        return hda_error(HDA_EPLUGIN, "plugin %s exports no %s symbol, so it is not an hda plugin",
                         file, HDA_PLUGIN_ENTRY);
    }
    /* POSIX guarantees a data pointer from dlsym() converts to the function
     * it names; memcpy keeps the conversion free of pedantic warnings. */
    hda_plugin_entry_fn entry;
    memcpy(&entry, &sym, sizeof entry);

    const hda_method *m = entry();
    if (!m) {
        dlclose(handle);
        return hda_error(HDA_EPLUGIN, "plugin %s returned no method table from %s()", file,
                         HDA_PLUGIN_ENTRY);
    }
    int st_check = check_table(m, file);
    if (st_check) {
        dlclose(handle);
        return st_check;
    }
    for (int i = 0; i < set->n; i++) {
        if (strcmp(set->plugin[i].method->name, m->name) == 0) {
            int s = hda_error(HDA_EPLUGIN,
                              "plugin %s defines method \"%s\", which %s already loaded",
                              file, m->name, set->plugin[i].file);
            dlclose(handle);
            return s;
        }
    }

    /* Grow the set before init(), so that nothing can fail after the plugin
     * has acquired state that would need a fini(). */
    hda_method *copy = normalised_copy(m);
    hda_plugin *grown = copy ? realloc(set->plugin, (size_t)(set->n + 1) * sizeof *grown) : NULL;
    if (!grown) {
        free(copy);
        dlclose(handle);
        return hda_error(HDA_ENOMEM, "out of memory loading plugin %s", file);
    }
    set->plugin = grown;

    void *state = NULL;
    if (copy->init) {
        hda_error_clear();
        if (copy->init(hda_host_services(), &state) != 0) {
            /* The plugin's own sentence lives in the buffer hda_error() is
             * about to overwrite, so it is copied out first. */
            char why[1024];
            snprintf(why, sizeof why, "%s", hda_errmsg());
            free(copy);
            dlclose(handle);
            if (why[0])
                return hda_error(HDA_EPLUGIN, "plugin %s failed to initialise: %s", file, why);
            return hda_error(HDA_EPLUGIN, "plugin %s failed to initialise and gave no reason",
                             file);
        }
    }

    hda_plugin *p = &set->plugin[set->n++];
    memset(p, 0, sizeof *p);
    snprintf(p->file, sizeof p->file, "%s", file);
    p->handle = handle;
    p->method = copy;
    p->state = state;
    return HDA_OK;
}

/* Whether the set already holds a plugin whose file has basename name; such a
 * file shadows any later one of that name. */
static int basename_loaded(const hda_plugins *set, const char *name)
{
    for (int i = 0; i < set->n; i++)
        if (strcmp(base_name(set->plugin[i].file), name) == 0)
            return 1;
    return 0;
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int is_plugin_name(const char *name)
{
    size_t n = strlen(name);
    return name[0] != '.' && n > 3 && strcmp(name + n - 3, ".so") == 0;
}

/* Loads the *.so files of one directory in name order.  Returns HDA_OK (also
 * for a directory that does not exist), else the first failure's status. */
static int load_dir(hda_plugins *set, const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) {
        if (errno == ENOENT || errno == ENOTDIR)
            return HDA_OK;
        return hda_error(HDA_EPLUGIN, "plugin directory %s cannot be read: %s", dir,
                         strerror(errno));
    }
    char **names = NULL;
    size_t n = 0, cap = 0;
    int status = HDA_OK;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!is_plugin_name(e->d_name))
            continue;
        if (n == cap) {
            size_t ncap = cap ? 2 * cap : 16;
            char **grown = realloc(names, ncap * sizeof *grown);
            if (!grown) {
                status = hda_error(HDA_ENOMEM, "out of memory listing plugin directory %s", dir);
                break;
            }
            names = grown;
            cap = ncap;
        }
        if (!(names[n] = strdup(e->d_name))) {
            status = hda_error(HDA_ENOMEM, "out of memory listing plugin directory %s", dir);
            break;
        }
        n++;
    }
    closedir(d);
    if (n > 1)
        qsort(names, n, sizeof *names, compare_names);

    size_t dlen = strlen(dir);
    /* "dir/" is written once; a trailing slash in the list is not doubled. */
    int slash = dlen > 0 && dir[dlen - 1] == '/' ? 0 : 1;
    for (size_t i = 0; i < n && status == HDA_OK; i++) {
        if (basename_loaded(set, names[i]))
            continue;
        size_t len = dlen + (size_t)slash + strlen(names[i]) + 1;
        char *path = malloc(len);
        if (!path) {
            status = hda_error(HDA_ENOMEM, "out of memory loading plugins from %s", dir);
            break;
        }
        snprintf(path, len, "%s%s%s", dir, slash ? "/" : "", names[i]);
        struct stat st;
        /* Directories named *.so are not plugins; anything else that fails to
         * open is reported, since the user put it where plugins live. */
        if (!(stat(path, &st) == 0 && S_ISDIR(st.st_mode)))
            status = hda_plugins_load_file(set, path);
        free(path);
    }
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return status;
}

/* Loads every *.so of each directory in the colon-separated list dirs.  A
 * directory that does not exist is skipped without a word: callers that were
 * given one explicitly check it themselves.  Returns HDA_OK, or the status of
 * the first failure, where loading stops; plugins loaded before it stay in
 * set, for the caller to unload. */
int hda_plugins_load_dirs(hda_plugins *set, const char *dirs)
{
    if (!dirs)
        return HDA_OK;
    char *list = strdup(dirs);
    if (!list)
        return hda_error(HDA_ENOMEM, "out of memory reading the plugin path");
    int status = HDA_OK;
    char *rest = list;
    while (status == HDA_OK && rest) {
        char *dir = rest;
        char *colon = strchr(rest, ':');
        if (colon) {
            *colon = '\0';
            rest = colon + 1;
        } else {
            rest = NULL;
        }
        /* An empty entry ("a::b", a trailing colon) names no directory. */
        if (*dir)
            status = load_dir(set, dir);
    }
    free(list);
    return status;
}

/* Returns the method called name, owned by set, or NULL (no error recorded:
 * the caller words the message, e.g. with hda_plugins_names()). */
const hda_method *hda_plugins_find(const hda_plugins *set, const char *name)
{
    if (!set || !name)
        return NULL;
    for (int i = 0; i < set->n; i++)
        if (strcmp(set->plugin[i].method->name, name) == 0)
            return set->plugin[i].method;
    return NULL;
}

/* Returns "a, b, c" in load order ("" for an empty set), or NULL when out of
 * memory; the caller frees it with free(). */
char *hda_plugins_names(const hda_plugins *set)
{
    size_t len = 1;
    for (int i = 0; i < set->n; i++)
        len += strlen(set->plugin[i].method->name) + 2;
    char *out = malloc(len);
    if (!out) {
        hda_error(HDA_ENOMEM, "out of memory listing plugin names");
        return NULL;
    }
    char *w = out;
    for (int i = 0; i < set->n; i++) {
        size_t n = strlen(set->plugin[i].method->name);
        if (i) {
            memcpy(w, ", ", 2);
            w += 2;
        }
        memcpy(w, set->plugin[i].method->name, n);
        w += n;
    }
    *w = '\0';
    return out;
}

/* Calls each plugin's fini, closes it and frees the set's storage, leaving
 * an empty set; safe on an empty or already unloaded set. */
void hda_plugins_unload(hda_plugins *set)
{
    if (!set)
        return;
    /* Reverse order, so a plugin never outlives one loaded before it. */
    for (int i = set->n - 1; i >= 0; i--) {
        hda_plugin *p = &set->plugin[i];
        if (p->method->fini)
            p->method->fini(p->state);
        free((void *)p->method);
        dlclose(p->handle);
    }
    free(set->plugin);
    set->plugin = NULL;
    set->n = 0;
}
