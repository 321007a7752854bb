/* The plugin loader: opens damping-method shared objects once plugin_check.c
 * vouched for them, checks their table against the ABI this hda speaks, and
 * keeps them, and the files that failed, in a set found by name. */
#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "hda/error.h"
#include "hda/plugin.h"
#include "plugin_check.h"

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

/* Loads file into set (zero-initialised before the first call), filling
 * *decl with what its note declares as far as it was read.  Returns HDA_OK,
 * or HDA_EPLUGIN (HDA_ENOMEM) with one sentence naming file; on failure the
 * handle is closed and set is unchanged.  The set owns the loaded plugin,
 * including the full-size copy of its table that set->plugin[i].method
 * points to, until hda_plugins_unload(). */
static int load_file(hda_plugins *set, const char *file, hda_plugin_decl *decl)
{
    memset(decl, 0, sizeof *decl);
    if (!set || !file || !*file)
        return hda_error(HDA_EPLUGIN, "no plugin file given");
    if (strlen(file) >= sizeof set->plugin[0].file)
        return hda_error(HDA_EPLUGIN, "plugin path %s is longer than %zu characters", file,
                         sizeof set->plugin[0].file - 1);
    /* Nothing of the file runs before this: dlopen() would run its
     * constructors.  The file is then opened again by name rather than as
     * /proc/self/fd/N: the check refused any file or directory that anyone
     * but the user and root can change, so nobody else can swap the file in
     * between, and glibc identifies loaded objects by name (a reused
     * descriptor number would return an earlier plugin's handle), while
     * debuggers and sanitizer symbolizers could not open another process's
     * /proc/self/fd to read the plugin's symbols. */
    int rc = hda_plugin_check_file(file, decl);
    if (rc)
        return rc;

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
    if (!st_check && strcmp(m->name, decl->method) != 0)
        st_check = hda_error(HDA_EPLUGIN,
                             "plugin %s declares method \"%s\" in its HDA_PLUGIN_DECLARE line "
                             "but its table defines \"%s\"; make them the same",
                             file, decl->method, m->name);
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

int hda_plugins_load_file(hda_plugins *set, const char *file)
{
    hda_plugin_decl decl;
    return load_file(set, file, &decl);
}

/* Keeps file's failure, whose sentence is the last error, in set->broken
 * under the method it declares, else its base name without ".so".  Returns
 * HDA_OK, or HDA_ENOMEM. */
static int add_broken(hda_plugins *set, const char *file, const hda_plugin_decl *decl)
{
    hda_plugin_broken *grown = realloc(set->broken, (size_t)(set->nbroken + 1) * sizeof *grown);
    if (!grown)
        return hda_error(HDA_ENOMEM, "out of memory noting the failure of plugin %s", file);
    set->broken = grown;
    hda_plugin_broken *b = &set->broken[set->nbroken++];
    memset(b, 0, sizeof *b);
    snprintf(b->file, sizeof b->file, "%s", file);
    snprintf(b->reason, sizeof b->reason, "%s", hda_errmsg());
    b->abi = decl ? decl->abi : 0;
    if (decl && decl->method[0]) {
        snprintf(b->method, sizeof b->method, "%s", decl->method);
    } else if (decl) {
        const char *base = strrchr(file, '/');
        base = base ? base + 1 : file;
        size_t n = strlen(base);
        if (n > 3 && strcmp(base + n - 3, ".so") == 0)
            n -= 3;
        if (n < sizeof b->method)
            memcpy(b->method, base, n);
    }
    return HDA_OK;
}

/* Whether the set already holds a plugin, loaded or broken, whose file has
 * basename name; such a file shadows any later one of that name, so that a
 * broken override is reported rather than silently replaced. */
static int basename_seen(const hda_plugins *set, const char *name)
{
    for (int i = 0; i < set->n; i++)
        if (strcmp(base_name(set->plugin[i].file), name) == 0)
            return 1;
    for (int i = 0; i < set->nbroken; i++)
        if (strcmp(base_name(set->broken[i].file), name) == 0)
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

/* Lists the plugin names (*.so, not hidden) of an open directory, sorted,
 * into *names (*n of them; the caller frees each and the array).  Returns
 * HDA_OK, or HDA_ENOMEM. */
static int list_dir(DIR *d, const char *dir, char ***names, size_t *n)
{
    size_t cap = 0;
    *names = NULL;
    *n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!is_plugin_name(e->d_name))
            continue;
        if (*n == cap) {
            size_t ncap = cap ? 2 * cap : 16;
            char **grown = realloc(*names, ncap * sizeof *grown);
            if (!grown)
                return hda_error(HDA_ENOMEM, "out of memory listing plugin directory %s", dir);
            *names = grown;
            cap = ncap;
        }
        if (!((*names)[*n] = strdup(e->d_name)))
            return hda_error(HDA_ENOMEM, "out of memory listing plugin directory %s", dir);
        (*n)++;
    }
    if (*n > 1)
        qsort(*names, *n, sizeof **names, compare_names);
    return HDA_OK;
}

/* Loads the *.so files of one directory in name order; a directory or file
 * that fails goes to set->broken.  Returns HDA_OK (also for a directory that
 * does not exist), or HDA_ENOMEM. */
static int load_dir(hda_plugins *set, const char *dir)
{
    char what[600];
    snprintf(what, sizeof what, "plugin directory %s", dir);
    DIR *d = opendir(dir);
    if (!d) {
        if (errno == ENOENT || errno == ENOTDIR)
            return HDA_OK;
        hda_error(HDA_EPLUGIN, "plugin directory %s cannot be read: %s", dir, strerror(errno));
        return add_broken(set, dir, NULL);
    }
    /* A directory others can change is skipped whole, in one sentence,
     * rather than once for each of its files. */
    if (hda_plugin_check_dir(dir, what) != HDA_OK) {
        closedir(d);
        return add_broken(set, dir, NULL);
    }
    char **names;
    size_t n;
    int status = list_dir(d, dir, &names, &n);
    closedir(d);

    size_t dlen = strlen(dir);
    /* "dir/" is written once; a trailing slash in the list is not doubled. */
    int slash = dlen > 0 && dir[dlen - 1] == '/' ? 0 : 1;
    for (size_t i = 0; i < n && status == HDA_OK; i++) {
        if (basename_seen(set, names[i]))
            continue;
        size_t len = dlen + (size_t)slash + strlen(names[i]) + 1;
        char *path = malloc(len);
        if (!path) {
            status = hda_error(HDA_ENOMEM, "out of memory loading plugins from %s", dir);
            break;
        }
        snprintf(path, len, "%s%s%s", dir, slash ? "/" : "", names[i]);
        struct stat st;
        hda_plugin_decl decl;
        /* Directories named *.so are not plugins; anything else that fails to
         * load is kept, since the user put it where plugins live. */
        if (!(stat(path, &st) == 0 && S_ISDIR(st.st_mode))) {
            int rc = load_file(set, path, &decl);
            if (rc == HDA_ENOMEM)
                status = rc;
            else if (rc)
                status = add_broken(set, path, &decl);
        }
        free(path);
    }
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return status;
}

/* Loads every *.so of each directory in the colon-separated list dirs.  A
 * directory that does not exist is skipped without a word: callers that were
 * given one explicitly check it themselves.  Returns HDA_OK, or HDA_ENOMEM,
 * where loading stops; what loaded before stays in set, for the caller to
 * unload. */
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

const hda_plugin_broken *hda_plugins_broken_for(const hda_plugins *set, const char *name)
{
    /* A refused directory is kept with no method name: it matches none. */
    if (!set || !name || !*name)
        return NULL;
    for (int i = 0; i < set->nbroken; i++)
        if (strcmp(set->broken[i].method, name) == 0)
            return &set->broken[i];
    return NULL;
}

int hda_plugins_missing(const hda_plugins *set, const char *name, hda_node node)
{
    const hda_plugin_broken *b = hda_plugins_broken_for(set, name);
    if (b) {
        /* The location comes from hda_node_error(); the status is the
         * plugin's, so that the command exits 4 rather than 2. */
        hda_node_error(node, "method '%s' is unavailable: %s", name, b->reason);
        char msg[2048];
        snprintf(msg, sizeof msg, "%s", hda_errmsg());
        return hda_error(HDA_EPLUGIN, "%s", msg);
    }
    char *names = set ? hda_plugins_names(set) : NULL;
    int rc = hda_node_error(node, "unknown method '%s'; loaded methods: %s", name,
                            names && *names ? names : "none");
    free(names);
    return rc;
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
    free(set->broken);
    set->broken = NULL;
    set->nbroken = 0;
}
