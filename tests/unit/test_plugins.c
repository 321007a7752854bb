/* The plugin loader against the test-only plugins of tests/plugins: every way
 * a plugin can be refused, and a good one loaded, found and unloaded. */
#include <dirent.h>
#include <elf.h>
#include <fcntl.h>
#include <signal.h>
#include <stdarg.h>
#include <dlfcn.h>
#include <stddef.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "hda/hda.h"
#include "../../core/src/plugin_check.h"
#include "unit.h"

/* Path of BUILD/tests/plugins/name into a static buffer (one at a time). */
static const char *plugin(const char *name)
{
    static char buf[2][1024];
    static int which;
    const char *build = getenv("HDA_BUILD");
    which ^= 1;
    snprintf(buf[which], sizeof buf[which], "%s/tests/plugins/%s", build ? build : "build",
             name);
    return buf[which];
}

/* Whether the last error message contains want; prints it when not. */
static int says(const char *want)
{
    if (strstr(hda_errmsg(), want))
        return 1;
    fprintf(stderr, "  message \"%s\" lacks \"%s\"\n", hda_errmsg(), want);
    return 0;
}

/* Loads one plugin that must be refused: HDA_EPLUGIN, nothing left in the
 * set, one line naming the file and holding each NULL-terminated key word. */
static void refused(const char *name, ...)
{
    hda_plugins set = {0};
    const char *file = plugin(name);
    hda_error_clear();
    int st = hda_plugins_load_file(&set, file);
    CU_ASSERT_EQUAL(st, HDA_EPLUGIN);
    CU_ASSERT_EQUAL(hda_errstatus(), HDA_EPLUGIN);
    CU_ASSERT_EQUAL(set.n, 0);
    CU_ASSERT(says(file));
    CU_ASSERT(strchr(hda_errmsg(), '\n') == NULL);
    va_list ap;
    va_start(ap, name);
    for (const char *w; (w = va_arg(ap, const char *)) != NULL;)
        CU_ASSERT(says(w));
    va_end(ap);
    hda_plugins_unload(&set);
}

static void test_missing_file(void)
{
    refused("no-such-plugin.so", "does not exist", NULL);
}

static void test_not_elf(void)
{
    refused("not-elf.so", "not a loadable shared object (", NULL);
}

static void test_directory(void)
{
    hda_plugins set = {0};
    char dir[1024];
    snprintf(dir, sizeof dir, "%s", plugin(""));
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, dir), HDA_EPLUGIN);
    CU_ASSERT(says("is a directory"));
    CU_ASSERT_EQUAL(set.n, 0);
}

static void test_no_entry(void) { refused("no-entry.so", "exports no hda_plugin_entry", NULL); }
static void test_null_entry(void) { refused("null-entry.so", "returned no method table from hda_plugin_entry()", NULL); }

/* ---- Refused before any of the plugin's code runs ---------------------- */

static char marker[1100];

/* Loads a plugin whose constructor would leave the marker file, which must
 * be refused with the key words and leave no marker: dlopen() was never
 * called on it. */
static void refused_unrun(const char *name, ...)
{
    unlink(marker);
    setenv("HDA_TEST_MARKER", marker, 1);
    hda_plugins set = {0};
    const char *file = plugin(name);
    int st = hda_plugins_load_file(&set, file);
    CU_ASSERT_EQUAL(st, HDA_EPLUGIN);
    CU_ASSERT_EQUAL(set.n, 0);
    CU_ASSERT(says(file));
    va_list ap;
    va_start(ap, name);
    for (const char *w; (w = va_arg(ap, const char *)) != NULL;)
        CU_ASSERT(says(w));
    va_end(ap);
    if (access(marker, F_OK) == 0) {
        fprintf(stderr, "  %s: its constructor ran (marker %s exists)\n", name, marker);
        CU_FAIL("the refused plugin's constructor ran");
    }
    unlink(marker);
    unsetenv("HDA_TEST_MARKER");
    hda_plugins_unload(&set);
}

/* The marker plugins do run when opened directly: the test above would
 * notice a loader that dlopen()s them. */
static void test_marker_works(void)
{
    unlink(marker);
    setenv("HDA_TEST_MARKER", marker, 1);
    void *h = dlopen(plugin("abi-new.so"), RTLD_NOW | RTLD_LOCAL);
    CU_ASSERT_PTR_NOT_NULL(h);
    CU_ASSERT_EQUAL(access(marker, F_OK), 0);
    if (h)
        dlclose(h);
    unlink(marker);
    unsetenv("HDA_TEST_MARKER");
}

static void test_abi_old(void)
{
    refused_unrun("abi-old.so", "declares hda plugin ABI 0, this hda speaks ABI 3",
                  "rebuild it against this hda's hda/plugin.h", NULL);
}

static void test_abi_new(void)
{
    refused_unrun("abi-new.so", "declares hda plugin ABI 4, this hda speaks ABI 3",
                  "upgrade hda or rebuild", NULL);
}

static void test_no_note(void)
{
    refused_unrun("no-note.so", "declares no hda plugin ABI", "HDA_PLUGIN_DECLARE", NULL);
}

static void test_bad_note(void)
{
    refused_unrun("bad-note.so", "not a loadable shared object (malformed ELF note at byte ",
                  "runs past its segment", NULL);
}

static void test_truncated(void)
{
    refused("truncated.so", "is truncated (segment ", "of a 2048-byte file)", NULL);
}

static void test_long_name(void)
{
    refused("long-name.so", "malformed hda note", "longer than 59 characters", NULL);
}

static void test_name_mismatch(void)
{
    refused("name-mismatch.so", "declares method \"test-note-name\"",
            "its table defines \"test-table-name\"", NULL);
}

/* The table is checked too: a note and a table that disagree. */
static void test_table_abi_old(void)
{
    refused("table-abi-old.so", "was built for hda plugin ABI 0, this hda speaks ABI 3", NULL);
}

static void test_table_abi_new(void)
{
    refused("table-abi-new.so", "ABI 4", "newer than ABI 3", NULL);
}

static void test_short_table(void)
{
    refused("short-table.so", "short method table", "needs at least", NULL);
}

static void test_no_summary(void) { refused("no-summary.so", "summary empty", NULL); }

static void test_init_fail(void)
{
    refused("init-fail.so", "failed to initialise",
            "licence file /nonexistent/test.lic is missing", NULL);
}

static void test_init_silent(void)
{
    refused("init-silent.so", "failed to initialise", "no reason", NULL);
}

static void test_undefined_symbol(void)
{
    refused("undefined.so", "not a loadable shared object", "hda_test_no_such_function", NULL);
}

static void test_good(void)
{
    const char *file = plugin("good.so");
    /* Our own reference keeps the object mapped after the loader's
     * dlclose(), so its counters can be read once it is unloaded. */
    void *watch = dlopen(file, RTLD_NOW | RTLD_LOCAL);
    CU_ASSERT_PTR_NOT_NULL_FATAL(watch);
    int *inits = dlsym(watch, "test_good_inits");
    int *finis = dlsym(watch, "test_good_finis");
    int *bad = dlsym(watch, "test_good_bad_state");
    CU_ASSERT_PTR_NOT_NULL_FATAL(inits);
    CU_ASSERT_PTR_NOT_NULL_FATAL(finis);
    CU_ASSERT_PTR_NOT_NULL_FATAL(bad);
    int inits0 = *inits, finis0 = *finis;

    hda_plugins set = {0};
    CU_ASSERT_EQUAL_FATAL(hda_plugins_load_file(&set, file), HDA_OK);
    CU_ASSERT_EQUAL_FATAL(set.n, 1);
    CU_ASSERT_EQUAL(*inits, inits0 + 1);
    CU_ASSERT_STRING_EQUAL(set.plugin[0].file, file);
    CU_ASSERT_PTR_NOT_NULL(set.plugin[0].state);
    const hda_method *m = hda_plugins_find(&set, "test-good");
    CU_ASSERT_PTR_NOT_NULL_FATAL(m);
    CU_ASSERT_PTR_EQUAL(m, set.plugin[0].method);
    CU_ASSERT_STRING_EQUAL(m->version, "1.2.3");
    CU_ASSERT_EQUAL(m->abi, HDA_ABI_VERSION);
    CU_ASSERT_PTR_NOT_NULL(m->init);
    CU_ASSERT_PTR_NULL(m->patch_parse);
    CU_ASSERT_PTR_NULL(hda_plugins_find(&set, "test-goo"));
    CU_ASSERT_PTR_NULL(hda_plugins_find(&set, "cld"));
    char *names = hda_plugins_names(&set);
    CU_ASSERT_STRING_EQUAL(names, "test-good");
    free(names);

    /* The same file again is the same object: no clash with itself. */
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, file), HDA_OK);
    CU_ASSERT_EQUAL(set.n, 1);
    CU_ASSERT_EQUAL(*inits, inits0 + 1);

    hda_plugins_unload(&set);
    CU_ASSERT_EQUAL(set.n, 0);
    CU_ASSERT_PTR_NULL(set.plugin);
    CU_ASSERT_EQUAL(*finis, finis0 + 1);
    CU_ASSERT_EQUAL(*bad, 0);
    hda_plugins_unload(&set); /* a second unload is harmless */
    dlclose(watch);
}

static void test_min_table(void)
{
    hda_plugins set = {0};
    CU_ASSERT_EQUAL_FATAL(hda_plugins_load_file(&set, plugin("min-table.so")), HDA_OK);
    const hda_method *m = hda_plugins_find(&set, "test-min");
    CU_ASSERT_PTR_NOT_NULL_FATAL(m);
    CU_ASSERT_EQUAL(m->size, offsetof(hda_method, init));
    /* Slots beyond the plugin's size read as absent, never as its memory. */
    CU_ASSERT_PTR_NULL(m->init);
    CU_ASSERT_PTR_NULL(m->fini);
    CU_ASSERT_PTR_NULL(m->patch_parse);
    CU_ASSERT_PTR_NULL(m->patch_free);
    CU_ASSERT_PTR_NULL(m->patch_fields);
    CU_ASSERT_PTR_NULL(m->patch_assemble);
    CU_ASSERT_PTR_NULL(m->patch_write);
    CU_ASSERT_PTR_NULL(m->patch_check);
    CU_ASSERT_PTR_NULL(m->patch_report);
    hda_plugins_unload(&set);
}

static void test_long_table(void)
{
    hda_plugins set = {0};
    CU_ASSERT_EQUAL_FATAL(hda_plugins_load_file(&set, plugin("long-table.so")), HDA_OK);
    const hda_method *m = hda_plugins_find(&set, "test-long");
    CU_ASSERT_PTR_NOT_NULL_FATAL(m);
    CU_ASSERT(m->size > sizeof(hda_method));
    CU_ASSERT_STRING_EQUAL(m->summary, "Has one slot more than this host knows");
    hda_plugins_unload(&set);
}

static void test_duplicate(void)
{
    hda_plugins set = {0};
    const char *a = plugin("dup-a.so");
    CU_ASSERT_EQUAL_FATAL(hda_plugins_load_file(&set, a), HDA_OK);
    const char *b = plugin("dup-b.so");
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, b), HDA_EPLUGIN);
    CU_ASSERT(says(a));
    CU_ASSERT(says(b));
    CU_ASSERT(says("\"test-dup\""));
    CU_ASSERT(says("already loaded"));
    CU_ASSERT_EQUAL(set.n, 1);
    CU_ASSERT_STRING_EQUAL(hda_plugins_find(&set, "test-dup")->version, "a");
    hda_plugins_unload(&set);
}

static void test_two_and_names(void)
{
    hda_plugins set = {0};
    CU_ASSERT_EQUAL_FATAL(hda_plugins_load_file(&set, plugin("good.so")), HDA_OK);
    CU_ASSERT_EQUAL_FATAL(hda_plugins_load_file(&set, plugin("min-table.so")), HDA_OK);
    CU_ASSERT_EQUAL_FATAL(hda_plugins_load_file(&set, plugin("dup-b.so")), HDA_OK);
    char *names = hda_plugins_names(&set);
    CU_ASSERT_STRING_EQUAL(names, "test-good, test-min, test-dup");
    free(names);
    CU_ASSERT_STRING_EQUAL(hda_plugins_find(&set, "test-min")->summary,
                           "Only the mandatory slots");
    hda_plugins_unload(&set);

    names = hda_plugins_names(&set);
    CU_ASSERT_STRING_EQUAL(names, "");
    free(names);
}

/* A bare file name must be the file in the current directory, not a search
 * of the dynamic linker's library path. */
static void test_bare_name(void)
{
    char cwd[2048], dir[1024];
    CU_ASSERT_PTR_NOT_NULL_FATAL(getcwd(cwd, sizeof cwd));
    snprintf(dir, sizeof dir, "%s", plugin(""));
    CU_ASSERT_EQUAL_FATAL(chdir(dir), 0);
    hda_plugins set = {0};
    int st = hda_plugins_load_file(&set, "good.so");
    int st2 = hda_plugins_load_file(&set, "not-elf.so");
    CU_ASSERT_EQUAL(chdir(cwd), 0);
    CU_ASSERT_EQUAL(st, HDA_OK);
    CU_ASSERT_EQUAL(set.n, 1);
    CU_ASSERT_EQUAL(st2, HDA_EPLUGIN);
    /* The message names the file as the user wrote it, without "./". */
    CU_ASSERT(says("plugin not-elf.so is not"));
    CU_ASSERT(strstr(hda_errmsg(), "./not-elf.so") == NULL);
    hda_plugins_unload(&set);
}

/* ---- Directories ------------------------------------------------------ */

static char scratch[1024];

static void copy_file(const char *from, const char *dir, const char *name)
{
    char to[1200];
    snprintf(to, sizeof to, "%s/%s", dir, name);
    FILE *in = fopen(from, "rb"), *out = fopen(to, "wb");
    CU_ASSERT_PTR_NOT_NULL_FATAL(in);
    CU_ASSERT_PTR_NOT_NULL_FATAL(out);
    char buf[8192];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0)
        CU_ASSERT_EQUAL(fwrite(buf, 1, n, out), n);
    fclose(in);
    CU_ASSERT_EQUAL(fclose(out), 0);
}

/* Removes every entry of dir (files, and empty directories in it). */
static void empty_dir(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char f[1500];
        snprintf(f, sizeof f, "%s/%s", dir, e->d_name);
        if (unlink(f) != 0)
            rmdir(f);
    }
    closedir(d);
}

/* Makes scratch/sub (emptied) and returns its path in a static buffer. */
static const char *subdir(const char *sub)
{
    static char buf[4][1200];
    static int which;
    which = (which + 1) % 4;
    snprintf(buf[which], sizeof buf[which], "%s/%s", scratch, sub);
    mkdir(scratch, 0777);
    mkdir(buf[which], 0777);
    empty_dir(buf[which]);
    struct stat st;
    CU_ASSERT_FATAL(stat(buf[which], &st) == 0 && S_ISDIR(st.st_mode));
    return buf[which];
}

static void test_dirs_shadow(void)
{
    const char *one = subdir("one"), *two = subdir("two");
    /* Same basename in both: the first directory's file wins. */
    copy_file(plugin("good.so"), one, "x.so");
    copy_file(plugin("dup-a.so"), two, "x.so");
    /* Sorted by name within a directory, whatever readdir() says. */
    copy_file(plugin("min-table.so"), two, "b.so");
    copy_file(plugin("long-table.so"), two, "a.so");
    /* Not plugins by name: ignored. */
    copy_file(plugin("not-elf.so"), two, "notes.txt");
    copy_file(plugin("not-elf.so"), two, ".hidden.so");
    char sub[1300];
    snprintf(sub, sizeof sub, "%s/dir.so", two);
    mkdir(sub, 0777);

    char list[4096];
    snprintf(list, sizeof list, "%s/missing::%s:%s/:", scratch, one, two);
    hda_plugins set = {0};
    int st = hda_plugins_load_dirs(&set, list);
    if (st)
        fprintf(stderr, "  %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(st, HDA_OK);
    CU_ASSERT_EQUAL_FATAL(set.n, 3);
    CU_ASSERT_STRING_EQUAL(set.plugin[0].method->name, "test-good");
    CU_ASSERT_STRING_EQUAL(set.plugin[1].method->name, "test-long");
    CU_ASSERT_STRING_EQUAL(set.plugin[2].method->name, "test-min");
    char want[1300];
    snprintf(want, sizeof want, "%s/a.so", two);
    CU_ASSERT_STRING_EQUAL(set.plugin[1].file, want);
    CU_ASSERT_PTR_NULL(hda_plugins_find(&set, "test-dup"));

    /* A file already in the set shadows a directory's file of that name. */
    CU_ASSERT_EQUAL(hda_plugins_load_dirs(&set, two), HDA_OK);
    CU_ASSERT_EQUAL(set.n, 3);
    hda_plugins_unload(&set);
    rmdir(sub);

    CU_ASSERT_EQUAL(hda_plugins_load_dirs(&set, ""), HDA_OK);
    CU_ASSERT_EQUAL(hda_plugins_load_dirs(&set, NULL), HDA_OK);
    CU_ASSERT_EQUAL(set.n, 0);
}

/* A failure in a directory costs that file only: loading goes on, and the
 * file is kept with its reason. */
static void test_dirs_failure(void)
{
    const char *one = subdir("one"), *two = subdir("two");
    copy_file(plugin("dup-a.so"), one, "first.so");
    copy_file(plugin("dup-b.so"), two, "second.so");
    copy_file(plugin("good.so"), two, "third.so");
    char list[4096];
    snprintf(list, sizeof list, "%s:%s", one, two);
    hda_plugins set = {0};
    CU_ASSERT_EQUAL(hda_plugins_load_dirs(&set, list), HDA_OK);
    CU_ASSERT_EQUAL(set.n, 2);
    CU_ASSERT_PTR_NOT_NULL(hda_plugins_find(&set, "test-good"));
    CU_ASSERT_EQUAL_FATAL(set.nbroken, 1);
    CU_ASSERT(strstr(set.broken[0].file, "second.so") != NULL);
    CU_ASSERT_STRING_EQUAL(set.broken[0].method, "test-dup");
    CU_ASSERT_EQUAL(set.broken[0].abi, HDA_ABI_VERSION);
    CU_ASSERT(strstr(set.broken[0].reason, "first.so already loaded") != NULL);
    /* The method stays available from the first file. */
    CU_ASSERT_STRING_EQUAL(hda_plugins_find(&set, "test-dup")->version, "a");
    hda_plugins_unload(&set);

    const char *bad = subdir("bad");
    copy_file(plugin("not-elf.so"), bad, "broken.so");
    CU_ASSERT_EQUAL(hda_plugins_load_dirs(&set, bad), HDA_OK);
    CU_ASSERT_EQUAL(set.n, 0);
    CU_ASSERT_EQUAL_FATAL(set.nbroken, 1);
    /* Nothing declared: known by its file name. */
    CU_ASSERT_STRING_EQUAL(set.broken[0].method, "broken");
    CU_ASSERT_EQUAL(set.broken[0].abi, 0);
    CU_ASSERT(strstr(set.broken[0].reason, "not a loadable shared object") != NULL);
    hda_plugins_unload(&set);
}

/* ---- File types and who may change them ------------------------------- */

static void on_alarm(int sig)
{
    (void)sig;
    static const char msg[] = "  the loader hung on a FIFO (no answer in 10 s)\n";
    if (write(2, msg, sizeof msg - 1) < 0) {
    }
    _exit(1);
}

/* A FIFO named like a plugin: dlopen() would block on it until a writer
 * came, so the loader must refuse it without opening it. */
static void test_fifo(void)
{
    const char *dir = subdir("fifo");
    char fifo[1300];
    snprintf(fifo, sizeof fifo, "%s/x.so", dir);
    CU_ASSERT_EQUAL_FATAL(mkfifo(fifo, 0600), 0);
    signal(SIGALRM, on_alarm);
    alarm(10);
    hda_plugins set = {0};
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, fifo), HDA_EPLUGIN);
    CU_ASSERT(says("is a FIFO, not a shared object"));
    CU_ASSERT_EQUAL(hda_plugins_load_dirs(&set, dir), HDA_OK);
    alarm(0);
    CU_ASSERT_EQUAL(set.n, 0);
    CU_ASSERT_EQUAL_FATAL(set.nbroken, 1);
    CU_ASSERT_STRING_EQUAL(set.broken[0].file, fifo);
    CU_ASSERT_STRING_EQUAL(set.broken[0].method, "x");
    CU_ASSERT(strstr(set.broken[0].reason, "is a FIFO") != NULL);
    hda_plugins_unload(&set);
}

static void test_device(void)
{
    hda_plugins set = {0};
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, "/dev/null"), HDA_EPLUGIN);
    CU_ASSERT(says("plugin /dev/null is a device, not a shared object"));
    CU_ASSERT_EQUAL(set.n, 0);
}

/* Copies good.so into dir as name with mode, returning the path. */
static const char *placed(const char *dir, const char *name, mode_t mode)
{
    static char path[1300];
    copy_file(plugin("good.so"), dir, name);
    snprintf(path, sizeof path, "%s/%s", dir, name);
    CU_ASSERT_EQUAL(chmod(path, mode), 0);
    return path;
}

static void test_writable_file(void)
{
    static const mode_t modes[] = {0666, 0646, 0664, 0622};
    for (size_t i = 0; i < sizeof modes / sizeof *modes; i++) {
        const char *f = placed(subdir("open"), "good.so", modes[i]);
        hda_plugins set = {0};
        CU_ASSERT_EQUAL(hda_plugins_load_file(&set, f), HDA_EPLUGIN);
        char want[64];
        snprintf(want, sizeof want, "is writable by others (mode %04o)", (unsigned)modes[i]);
        CU_ASSERT(says(want));
        CU_ASSERT(says("chmod go-w"));
        CU_ASSERT_EQUAL(set.n, 0);
    }
    /* Read and execute bits for others are fine. */
    const char *f = placed(subdir("open"), "good.so", 0755);
    hda_plugins set = {0};
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, f), HDA_OK);
    hda_plugins_unload(&set);
}

static void test_writable_dir(void)
{
    const char *dir = subdir("loose");
    const char *f = placed(dir, "good.so", 0644);
    CU_ASSERT_EQUAL(chmod(dir, 0777), 0);
    hda_plugins set = {0};
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, f), HDA_EPLUGIN);
    CU_ASSERT(says("which is writable by others (mode 0777, not sticky)"));
    /* Through the directory: one entry for the directory, none loaded. */
    CU_ASSERT_EQUAL(hda_plugins_load_dirs(&set, dir), HDA_OK);
    CU_ASSERT_EQUAL(set.n, 0);
    CU_ASSERT_EQUAL_FATAL(set.nbroken, 1);
    CU_ASSERT_STRING_EQUAL(set.broken[0].file, dir);
    CU_ASSERT(strstr(set.broken[0].reason, "plugin directory ") != NULL);
    CU_ASSERT(strstr(set.broken[0].reason, "is writable by others (mode 0777, not sticky)") !=
              NULL);
    hda_plugins_unload(&set);

    /* A writable directory higher up is as bad as the plugin's own. */
    char deep[1400];
    snprintf(deep, sizeof deep, "%s/deeper", dir);
    CU_ASSERT_EQUAL(mkdir(deep, 0755), 0);
    f = placed(deep, "good.so", 0644);
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, f), HDA_EPLUGIN);
    CU_ASSERT(says("lies in "));
    CU_ASSERT(says("/loose, which is writable by others"));
    unlink(f);
    rmdir(deep);

    /* Sticky, like /tmp: others may add files but not replace this one. */
    f = placed(dir, "good.so", 0644);
    CU_ASSERT_EQUAL(chmod(dir, 01777), 0);
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, f), HDA_OK);
    CU_ASSERT_EQUAL(set.n, 1);
    hda_plugins_unload(&set);
    CU_ASSERT_EQUAL(chmod(dir, 0755), 0);
}

/* A link in a trusted directory to a file in a loose one is refused for
 * the file's directory. */
static void test_symlink(void)
{
    const char *loose = subdir("loose"), *safe = subdir("safe");
    char target[1300], link[1300];
    char *abs = realpath(placed(loose, "real.so", 0644), NULL);
    CU_ASSERT_PTR_NOT_NULL_FATAL(abs);
    snprintf(target, sizeof target, "%s", abs);
    free(abs);
    CU_ASSERT_EQUAL(chmod(loose, 0777), 0);
    snprintf(link, sizeof link, "%s/link.so", safe);
    CU_ASSERT_EQUAL_FATAL(symlink(target, link), 0);
    hda_plugins set = {0};
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, link), HDA_EPLUGIN);
    CU_ASSERT(says("plugin "));
    CU_ASSERT(says("/link.so lies in "));
    CU_ASSERT(says("/loose, which is writable by others"));
    CU_ASSERT_EQUAL(chmod(loose, 0755), 0);
    /* The same link to a trusted file loads. */
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, link), HDA_OK);
    CU_ASSERT_EQUAL(set.n, 1);
    hda_plugins_unload(&set);
    unlink(link);
}

/* Files and directories of another user are refused; only root can make
 * them, so the check is skipped (and says so) for anyone else. */
static void test_other_owner(void)
{
    if (geteuid() != 0) {
        fprintf(stderr, "  (not root: no file of another user can be made; skipped)\n");
        return;
    }
    const char *dir = subdir("theirs");
    const char *f = placed(dir, "good.so", 0644);
    CU_ASSERT_EQUAL_FATAL(chown(f, 65534, 65534), 0);
    hda_plugins set = {0};
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, f), HDA_EPLUGIN);
    CU_ASSERT(says("belongs to user 65534, not to you or root"));
    CU_ASSERT_EQUAL(chown(f, 0, 0), 0);
    CU_ASSERT_EQUAL_FATAL(chown(dir, 65534, 65534), 0);
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, f), HDA_EPLUGIN);
    CU_ASSERT(says("which belongs to user 65534, not to you or root"));
    CU_ASSERT_EQUAL(chown(dir, 0, 0), 0);
    CU_ASSERT_EQUAL(set.n, 0);
}

/* ---- Malformed and truncated ELF files --------------------------------- */

/* good.so's bytes (static; *len receives the size). */
static unsigned char *good_bytes(size_t *len)
{
    static unsigned char buf[1 << 20];
    static size_t n;
    if (!n) {
        FILE *in = fopen(plugin("good.so"), "rb");
        CU_ASSERT_PTR_NOT_NULL_FATAL(in);
        n = fread(buf, 1, sizeof buf, in);
        fclose(in);
        CU_ASSERT_FATAL(n > sizeof(Elf64_Ehdr) && n < sizeof buf);
    }
    *len = n;
    return buf;
}

/* Writes len bytes as scratch/elf/name.so and returns its path. */
static const char *write_plugin(const char *name, const unsigned char *bytes, size_t len)
{
    static char path[1300];
    const char *dir = subdir("elf");
    snprintf(path, sizeof path, "%s/%s.so", dir, name);
    FILE *out = fopen(path, "wb");
    CU_ASSERT_PTR_NOT_NULL_FATAL(out);
    CU_ASSERT_EQUAL(fwrite(bytes, 1, len, out), len);
    CU_ASSERT_EQUAL(fclose(out), 0);
    return path;
}

/* Each header field a loader relies on, broken on purpose, refused by
 * hda_plugins_load_file() with its own words before dlopen(). */
static void test_elf_headers(void)
{
    size_t n;
    const unsigned char *good = good_bytes(&n);
    static unsigned char bad[1 << 20];
    const Elf64_Ehdr *eh = (const Elf64_Ehdr *)good;
    struct {
        const char *name, *want;
        size_t off;
        unsigned char byte;
    } cases[] = {
        {"class32", "a 32-bit ELF file; this hda loads 64-bit plugins", EI_CLASS, ELFCLASS32},
        {"classbad", "an invalid ELF class", EI_CLASS, 7},
        {"bigendian", "its byte order is not this machine's", EI_DATA, ELFDATA2MSB},
        {"version", "unknown ELF version", EI_VERSION, 9},
        {"exec", "is an executable, not a shared object", offsetof(Elf64_Ehdr, e_type), ET_EXEC},
        {"object", "is an object file (.o), not a shared object", offsetof(Elf64_Ehdr, e_type),
         ET_REL},
        {"machine", "is built for another processor (ELF machine 40, this hda runs on ",
         offsetof(Elf64_Ehdr, e_machine), 40 /* EM_ARM */},
        {"phentsize", "malformed ELF header", offsetof(Elf64_Ehdr, e_phentsize), 32},
        {"phoff", "its program headers end past its", offsetof(Elf64_Ehdr, e_phoff) + 3, 0x7f},
        {"magic", "not an ELF file", 1, 'X'},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        memcpy(bad, good, n);
        bad[cases[i].off] = cases[i].byte;
        if (!strcmp(cases[i].name, "machine"))
            bad[cases[i].off + 1] = 0;
        const char *f = write_plugin(cases[i].name, bad, n);
        hda_plugins set = {0};
        CU_ASSERT_EQUAL(hda_plugins_load_file(&set, f), HDA_EPLUGIN);
        if (!says(cases[i].want))
            fprintf(stderr, "  (case %s)\n", cases[i].name);
        CU_ASSERT(says(f));
        CU_ASSERT_EQUAL(set.n, 0);
    }
    /* A note segment that claims more bytes than the file has. */
    memcpy(bad, good, n);
    Elf64_Phdr *ph = (Elf64_Phdr *)(bad + eh->e_phoff);
    int note = -1;
    for (int i = 0; i < eh->e_phnum; i++)
        if (ph[i].p_type == PT_NOTE)
            note = i;
    CU_ASSERT_FATAL(note >= 0);
    ph[note].p_filesz = (Elf64_Xword)n;
    const char *f = write_plugin("notepast", bad, n);
    hda_plugins set = {0};
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, f), HDA_EPLUGIN);
    CU_ASSERT(says("is truncated (segment "));
    /* An empty file. */
    f = write_plugin("empty", good, 0);
    CU_ASSERT_EQUAL(hda_plugins_load_file(&set, f), HDA_EPLUGIN);
    CU_ASSERT(says("is an empty file, not a shared object"));
}

/* xorshift64*: the property tests' own generator, seeded and printed. */
static unsigned long long rng_state;
static unsigned long long rng_next(void)
{
    if (!rng_state)
        rng_state = 1; /* xorshift stays at 0 forever */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717ull;
}

static unsigned long long test_seed(void)
{
    const char *env = getenv("HDA_TEST_SEED");
    return env && *env ? strtoull(env, NULL, 0) : 2385;
}

/* Where the last segment the dynamic linker maps or reads ends in good.so:
 * past it lie only section headers and debug information. */
static size_t segments_end(const unsigned char *elf)
{
    const Elf64_Ehdr *eh = (const Elf64_Ehdr *)elf;
    const Elf64_Phdr *ph = (const Elf64_Phdr *)(elf + eh->e_phoff);
    size_t end = 0;
    for (int i = 0; i < eh->e_phnum; i++)
        if (ph[i].p_type == PT_LOAD || ph[i].p_type == PT_DYNAMIC || ph[i].p_type == PT_NOTE)
            if (ph[i].p_offset + ph[i].p_filesz > end)
                end = ph[i].p_offset + ph[i].p_filesz;
    return end;
}

/* good.so cut at every length up to 600 bytes and at random lengths: a cut
 * into its segments is refused before dlopen() with one sentence naming the
 * file; a cut past them (section headers, debug information, which the
 * dynamic linker never reads) passes the scanner. */
static void test_truncations(void)
{
    size_t n;
    const unsigned char *good = good_bytes(&n);
    size_t end = segments_end(good);
    CU_ASSERT_FATAL(end > 600 && end <= n);
    unsigned long long seed = test_seed();
    rng_state = seed;
    int bad = 0, cut_in = 0, cut_past = 0;
    for (int k = 0; k < 800 && bad < 5; k++) {
        size_t len = k < 600 ? (size_t)k : (size_t)(rng_next() % n);
        const char *f = write_plugin("cut", good, len);
        int st;
        if (len < end) {
            hda_plugins set = {0};
            st = hda_plugins_load_file(&set, f);
            int worded = strstr(hda_errmsg(), f) != NULL &&
                         (strstr(hda_errmsg(), "truncated") ||
                          strstr(hda_errmsg(), "empty file") ||
                          strstr(hda_errmsg(), "not an ELF file"));
            if (st != HDA_EPLUGIN || set.n != 0 || !worded)
                st = -1;
            hda_plugins_unload(&set);
            cut_in++;
        } else {
            int fd = open(f, O_RDONLY);
            CU_ASSERT_FATAL(fd >= 0);
            hda_plugin_decl decl;
            st = hda_plugin_scan_elf(fd, len, f, &decl) == HDA_OK ? HDA_EPLUGIN : -1;
            close(fd);
            cut_past++;
        }
        if (st != HDA_EPLUGIN) {
            fprintf(stderr,
                    "  seed %llu: good.so cut at %zu of %zu bytes (segments end at %zu): "
                    "\"%s\"\n",
                    seed, len, n, end, hda_errmsg());
            bad++;
        }
    }
    CU_ASSERT_EQUAL(bad, 0);
    CU_ASSERT(cut_in > 600);
    CU_ASSERT(cut_past > 0);
}

/* Random bytes over good.so's headers and notes, read by the ELF scanner
 * alone (an accepted one would go on to dlopen(), whose robustness is not
 * hda's to test): a verdict every time, never a crash, and an accepted
 * file always declares this ABI and a terminated name. */
static void test_corruptions(void)
{
    size_t n;
    const unsigned char *good = good_bytes(&n);
    static unsigned char bad[1 << 20];
    unsigned long long seed = test_seed();
    rng_state = seed ^ 0x9e3779b97f4a7c15ull;
    int accepted = 0, refused_n = 0, wrong = 0;
    const char *f = write_plugin("corrupt", good, n);
    for (int k = 0; k < 3000 && wrong < 5; k++) {
        memcpy(bad, good, n);
        int flips = 1 + (int)(rng_next() % 8);
        for (int j = 0; j < flips; j++)
            bad[rng_next() % 1024] = (unsigned char)rng_next();
        FILE *out = fopen(f, "wb");
        CU_ASSERT_PTR_NOT_NULL_FATAL(out);
        fwrite(bad, 1, n, out);
        fclose(out);
        int fd = open(f, O_RDONLY);
        CU_ASSERT_FATAL(fd >= 0);
        hda_plugin_decl decl;
        int st = hda_plugin_scan_elf(fd, n, f, &decl);
        close(fd);
        if (st == HDA_OK && decl.found && decl.abi == HDA_ABI_VERSION && decl.method[0] &&
            memchr(decl.method, '\0', sizeof decl.method))
            accepted++;
        else if (st == HDA_EPLUGIN && strstr(hda_errmsg(), f))
            refused_n++;
        else {
            fprintf(stderr, "  seed %llu, case %d: status %d, \"%s\"\n", seed, k, st,
                    hda_errmsg());
            wrong++;
        }
    }
    fprintf(stderr, "  corruptions (seed %llu): %d accepted, %d refused, %d wrong\n", seed,
            accepted, refused_n, wrong);
    CU_ASSERT_EQUAL(wrong, 0);
    /* Both verdicts occur, or the test would prove little. */
    CU_ASSERT(accepted > 0);
    CU_ASSERT(refused_n > 0);
}

/* ---- Broken plugins in directories -------------------------------------- */

/* A broken file is kept under its declared method and shadows a later file
 * of its name; hda_plugins_missing() words the failure for a config. */
static void test_broken_kept(void)
{
    const char *one = subdir("one"), *two = subdir("two");
    copy_file(plugin("abi-new.so"), one, "x.so");
    copy_file(plugin("good.so"), two, "x.so");
    copy_file(plugin("min-table.so"), two, "y.so");
    char list[4096];
    snprintf(list, sizeof list, "%s:%s", one, two);
    hda_plugins set = {0};
    CU_ASSERT_EQUAL_FATAL(hda_plugins_load_dirs(&set, list), HDA_OK);
    CU_ASSERT_EQUAL(set.n, 1);
    CU_ASSERT_PTR_NOT_NULL(hda_plugins_find(&set, "test-min"));
    CU_ASSERT_PTR_NULL(hda_plugins_find(&set, "test-good"));
    CU_ASSERT_EQUAL_FATAL(set.nbroken, 1);
    const hda_plugin_broken *b = hda_plugins_broken_for(&set, "test-abi-new");
    CU_ASSERT_PTR_NOT_NULL_FATAL(b);
    CU_ASSERT_EQUAL(b->abi, HDA_ABI_VERSION + 1);
    CU_ASSERT(strstr(b->file, "/one/x.so") != NULL);
    char newer[64]; /* abi-new.so declares the ABI after this one */
    snprintf(newer, sizeof newer, "declares hda plugin ABI %d", HDA_ABI_VERSION + 1);
    CU_ASSERT(strstr(b->reason, newer) != NULL);
    CU_ASSERT_PTR_NULL(hda_plugins_broken_for(&set, "test-good"));

    hda_doc *doc;
    CU_ASSERT_EQUAL_FATAL(hda_doc_load_string("patches:\n  - method: test-abi-new\n"
                                              "  - method: magnets\n",
                                              "beam.yaml", &doc),
                          HDA_OK);
    hda_node patches = hda_node_get(hda_doc_root(doc), "patches");
    hda_node m0 = hda_node_get(hda_node_at(patches, 0), "method");
    hda_node m1 = hda_node_get(hda_node_at(patches, 1), "method");
    CU_ASSERT_EQUAL(hda_plugins_missing(&set, "test-abi-new", m0), HDA_EPLUGIN);
    CU_ASSERT_EQUAL(hda_errstatus(), HDA_EPLUGIN);
    CU_ASSERT(says("beam.yaml:2:13: patches[0].method: method 'test-abi-new' is unavailable: "
                   "plugin "));
    CU_ASSERT(says(newer));
    CU_ASSERT_EQUAL(hda_plugins_missing(&set, "magnets", m1), HDA_EINPUT);
    CU_ASSERT(says("beam.yaml:3:13: patches[1].method: unknown method 'magnets'; loaded "
                   "methods: test-min"));
    hda_doc_free(doc);
    hda_plugins_unload(&set);
    CU_ASSERT_EQUAL(set.nbroken, 0);
    CU_ASSERT_PTR_NULL(set.broken);
}

static void test_host_table(void)
{
    const hda_host *h = hda_host_services();
    CU_ASSERT_PTR_NOT_NULL_FATAL(h);
    CU_ASSERT_EQUAL(h->abi, HDA_ABI_VERSION);
    CU_ASSERT_EQUAL(h->size, sizeof(hda_host));
    /* Every slot is filled: a plugin may call any of them. */
    CU_ASSERT(h->error && h->warn && h->node_error);
    CU_ASSERT(h->node_get && h->node_len && h->node_at && h->node_kind && h->node_scalar);
    CU_ASSERT(h->node_check_keys && h->node_number && h->cfg_number && h->cfg_int);
    CU_ASSERT(h->cfg_string && h->cfg_numbers);
    CU_ASSERT(h->library_resolve && h->library_transducer && h->library_transducer_names);
    CU_ASSERT(h->material_modulus != NULL);
    CU_ASSERT(h->build_model && h->build_layer && h->build_term && h->build_add);
    CU_ASSERT(h->build_loop && h->build_mass);
    CU_ASSERT(h->modes_solve && h->modes_free && h->frf_ws_new && h->frf_ws_free);
    CU_ASSERT(h->frf_solve && h->element_dofs && h->element_at && h->point_force);
    CU_ASSERT(h->energy_elements && h->mode_lobes && h->frf_point);
    CU_ASSERT(h->loss_mse && h->loss_complex && h->loss_half_power);
    CU_ASSERT(h->mode_at_own_frequency != NULL);
    CU_ASSERT_PTR_EQUAL(h->error, hda_error);
    CU_ASSERT_PTR_EQUAL(h->modes_solve, hda_modes_solve);
    CU_ASSERT_PTR_EQUAL(h, hda_host_services());
}

static void cleanup_scratch(void)
{
    static const char *subs[] = {"one", "two", "bad", "fifo", "open", "loose", "safe", "theirs",
                                 "elf"};
    for (size_t i = 0; i < sizeof subs / sizeof *subs; i++) {
        char d[1200];
        snprintf(d, sizeof d, "%s/%s", scratch, subs[i]);
        empty_dir(d);
        rmdir(d);
    }
    rmdir(scratch);
}

int main(void)
{
    const char *build = getenv("HDA_BUILD");
    snprintf(scratch, sizeof scratch, "%s/tests/tmp-plugins-%ld", build ? build : "build",
             (long)getpid());
    snprintf(marker, sizeof marker, "%s/marker", scratch);
    mkdir(scratch, 0755);
    fprintf(stderr, "plugins: property tests with seed %llu (HDA_TEST_SEED)\n", test_seed());
    static const unit_test tests[] = {
        {"missing file", test_missing_file},
        {"not a shared object", test_not_elf},
        {"a directory", test_directory},
        {"no entry symbol", test_no_entry},
        {"entry returns NULL", test_null_entry},
        {"marker plugins run when opened", test_marker_works},
        {"ABI 0 in the note, never run", test_abi_old},
        {"newer ABI in the note, never run", test_abi_new},
        {"no note, never run", test_no_note},
        {"malformed note, never run", test_bad_note},
        {"truncated file", test_truncated},
        {"unterminated name in the note", test_long_name},
        {"note and table name differ", test_name_mismatch},
        {"table ABI 0 under a good note", test_table_abi_old},
        {"newer table ABI under a good note", test_table_abi_new},
        {"a FIFO", test_fifo},
        {"a device", test_device},
        {"writable by others: file", test_writable_file},
        {"writable by others: directories, sticky", test_writable_dir},
        {"symbolic link into a loose directory", test_symlink},
        {"another user's file and directory", test_other_owner},
        {"ELF header fields", test_elf_headers},
        {"truncated at every length (seeded)", test_truncations},
        {"random corruption, scanner only (seeded)", test_corruptions},
        {"broken file kept, shadowing, missing method", test_broken_kept},
        {"short table", test_short_table},
        {"missing summary", test_no_summary},
        {"init fails with a message", test_init_fail},
        {"init fails silently", test_init_silent},
        {"undefined symbol", test_undefined_symbol},
        {"good plugin: load, find, unload", test_good},
        {"minimal v1 table", test_min_table},
        {"longer table of the same ABI", test_long_table},
        {"duplicate method name", test_duplicate},
        {"several plugins and their names", test_two_and_names},
        {"bare file name", test_bare_name},
        {"directories: order and shadowing", test_dirs_shadow},
        {"directories: failures", test_dirs_failure},
        {"host table", test_host_table},
        {NULL, NULL},
    };
    int rc = unit_run("plugins", tests);
    cleanup_scratch();
    return rc;
}
