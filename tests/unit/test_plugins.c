/* The plugin loader against the test-only plugins of tests/plugins: every way
 * a plugin can be refused, and a good one loaded, found and unloaded. */
#include <dirent.h>
#include <stdarg.h>
#include <dlfcn.h>
#include <stddef.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "hda/hda.h"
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

static void test_abi_old(void)
{
    refused("abi-old.so", "was built for hda plugin ABI 0, this hda speaks ABI 1", NULL);
}

static void test_abi_new(void)
{
    refused("abi-new.so", "ABI 2", "newer than ABI 1", NULL);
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

static void test_dirs_failure(void)
{
    const char *one = subdir("one"), *two = subdir("two");
    copy_file(plugin("dup-a.so"), one, "first.so");
    copy_file(plugin("dup-b.so"), two, "second.so");
    copy_file(plugin("good.so"), two, "third.so");
    char list[4096];
    snprintf(list, sizeof list, "%s:%s", one, two);
    hda_plugins set = {0};
    CU_ASSERT_EQUAL(hda_plugins_load_dirs(&set, list), HDA_EPLUGIN);
    CU_ASSERT(says("first.so"));
    CU_ASSERT(says("second.so"));
    /* Loading stops at the failure; what loaded before stays for unload. */
    CU_ASSERT_EQUAL(set.n, 1);
    hda_plugins_unload(&set);

    const char *bad = subdir("bad");
    copy_file(plugin("not-elf.so"), bad, "broken.so");
    CU_ASSERT_EQUAL(hda_plugins_load_dirs(&set, bad), HDA_EPLUGIN);
    CU_ASSERT(says("broken.so"));
    CU_ASSERT(says("not a loadable shared object"));
    CU_ASSERT_EQUAL(set.n, 0);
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
    static const char *subs[] = {"one", "two", "bad"};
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
    static const unit_test tests[] = {
        {"missing file", test_missing_file},
        {"not a shared object", test_not_elf},
        {"a directory", test_directory},
        {"no entry symbol", test_no_entry},
        {"entry returns NULL", test_null_entry},
        {"ABI 0", test_abi_old},
        {"newer ABI", test_abi_new},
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
