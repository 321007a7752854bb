/* Unit tests of the sweep engine (hda/sweep.h): key-path rewriting on
 * hostile paths gives a config whose node holds the value and nothing else
 * changed; bad values and requests fail with a sentence naming the option
 * and the value; points evaluate the same on one thread and on several. */
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

static hda_plugins plugins;

static hda_config *load(const char *yaml)
{
    hda_config *cfg = NULL;
    if (hda_config_load_string(yaml, "t.yaml", unit_datadir(), &cfg) != HDA_OK)
        fprintf(stderr, "  config: %s\n", hda_errmsg());
    return cfg;
}

/* Block and flow mappings, a key holding dots, a multi-byte comment before
 * the nodes (byte offsets, not characters), a block sequence span. */
static const char *const base =
    "# \xe2\x89\x88 comment with multi-byte characters \xe2\x80\x94 \xc2\xb0\n"
    "hda: 1\n"
    "name: hostile\n"
    "beam:\n"
    "  length: 286.8 mm\n"
    "  width: 40 mm\n"
    "  thickness: 2 mm\n"
    "  material: Al-6082\n"
    "  boundary: clamped-free\n"
    "mesh: {elements: 40}\n"
    "analysis: {modes: 2, temperature: 20 degC, force_at: 0.02, response_at: 1.0,\n"
    "           band: [1 Hz, 1000 Hz]}\n"
    "materials:\n"
    "  my.alloy.v2: {youngs_modulus: 71 GPa, density: 2710 kg/m^3, loss_factor: 1e-4}\n"
    "patches:\n"
    "  - method: cld\n"
    "    span:\n"
    "      - 0.433\n"
    "      - 0.633  # \xe2\x89\x88 20 %\n"
    "    core: {material: ISD112, thickness: 0.254 mm}\n"
    "    constraining:\n"
    "      material: Al-6082\n"
    "      thickness: 0.5 mm\n";

/* The scalar at a plain dotted path of cfg (no indices but [0] of patches). */
static const char *scalar_at(const hda_config *cfg, const char *const *keys)
{
    hda_node n = hda_doc_root(cfg->doc);
    for (; *keys; keys++)
        n = !strcmp(*keys, "[0]") ? hda_node_at(n, 0) : hda_node_get(n, *keys);
    return hda_node_scalar(n);
}

/* Rewrites with --param set at each key path and checks the rewritten
 * config: it loads, the node holds the value, the original's other values
 * are untouched. */
static void test_key_paths(void)
{
    hda_config *cfg = load(base);
    CU_ASSERT_PTR_NOT_NULL_FATAL(cfg);
    static const struct {
        const char *path, *value;
        const char *keys[6];
    } cases[] = {
        {"beam.thickness", "2.5 mm", {"beam", "thickness", NULL}},
        {"mesh.elements", "50", {"mesh", "elements", NULL}},          /* flow mapping */
        {"analysis.peak_energy", "0.8", {"analysis", "peak_energy", NULL}}, /* added to a flow map */
        {"analysis.band", "[2 Hz, 900 Hz];[1 Hz, 800 Hz]", {"analysis", "band", NULL}},
        {"materials.my.alloy.v2.density", "2720 kg/m^3", {"materials", "my.alloy.v2", "density", NULL}},
        {"patches[0].core.thickness", "0.3 mm", {"patches", "[0]", "core", "thickness", NULL}},
        {"patches[0].constraining.thickness", "1 mm",
         {"patches", "[0]", "constraining", "thickness", NULL}},
        {"patches[0].width", "30 mm", {"patches", "[0]", "width", NULL}}, /* added to a block map */
        {"design.budget", "0.01 kg", {"design", "budget", NULL}},         /* a new top-level key */
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        hda_sweep_spec spec = {.param = "set", .key = cases[k].path, .values = cases[k].value};
        hda_sweep s;
        int rc = hda_sweep_new(cfg, &plugins, unit_datadir(), &spec, &s);
        if (rc)
            fprintf(stderr, "  %s: %s\n", cases[k].path, hda_errmsg());
        CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
        char *text = hda_sweep_point_text(&s, 0);
        CU_ASSERT_PTR_NOT_NULL_FATAL(text);
        hda_config *pc = NULL;
        rc = hda_config_load_string(text, "t.yaml", unit_datadir(), &pc);
        const char *got = rc ? NULL : scalar_at(pc, cases[k].keys);
        /* A flow sequence value is no scalar: its source text is the value. */
        int same = got ? !strcmp(got, s.value[0].text) : strstr(text, s.value[0].text) != NULL;
        if (rc || !same)
            fprintf(stderr, "  %s = %s: load %d (%s), got '%s'\n%s\n", cases[k].path,
                    cases[k].value, rc, rc ? hda_errmsg() : "", got ? got : "(none)", text);
        CU_ASSERT_EQUAL(rc, HDA_OK);
        CU_ASSERT(same);
        /* Untouched elsewhere: the beam's width and the patch's span. */
        if (!rc) {
            static const char *const width[] = {"beam", "width", NULL};
            CU_ASSERT_STRING_EQUAL(scalar_at(pc, width), "40 mm");
            CU_ASSERT_EQUAL(pc->npatch, 1);
            CU_ASSERT_DOUBLE_EQUAL(pc->patch[0].span[0], 0.433, 1e-12);
        }
        hda_config_free(pc);
        free(text);
        hda_sweep_free(&s);
    }
    hda_config_free(cfg);
}

/* Rewrites that must be refused, with the reason in the sentence. */
static void test_bad_requests(void)
{
    hda_config *cfg = load(base);
    CU_ASSERT_PTR_NOT_NULL_FATAL(cfg);
    static const struct {
        hda_sweep_spec spec;
        const char *says;
    } cases[] = {
        {{.param = "set", .key = "patches[4].span", .values = "1"}, "patches has 1 item, no [4]"},
        {{.param = "set", .key = "patches[x].span", .values = "1"}, "expected an index such as [0] at '[x].span'"},
        {{.param = "set", .key = "patches[-1]", .values = "1"}, "expected an index"},
        {{.param = "set", .key = "patches[0", .values = "1"}, "expected an index"},
        {{.param = "set", .key = "beam..width", .values = "1"}, "expected a key name at '..width'"},
        {{.param = "set", .key = "beam[0]", .values = "1"}, "'beam' is not a sequence"},
        {{.param = "set", .key = "name.first", .values = "1"}, "'name' is not a mapping"},
        {{.param = "set", .key = "patches[0].span.x", .values = "1"}, "'patches[0].span' is not a mapping"},
        {{.param = "set", .key = "patches.x", .values = "1"}, "'patches' is not a mapping"},
        {{.param = "set", .key = "design.x[0]", .values = "1"}, "cannot add a sequence item"},
        {{.param = "set", .key = "a.b.c.d.e.f.g.h.i.j.k.l.m.n.o.p.q.r.s.t.u.v.w.x.y.z.a.b.c.d.e.f.g", .values = "1"}, "is too long"},
        {{.param = "set", .values = "1"}, "--param set needs --key PATH"},
        {{.param = "length", .key = "beam.width", .values = "0.1"}, "--key applies to --param set only"},
        {{.param = "thickness", .layer = "glue", .values = "1mm"}, "--layer expects core or constraining, got 'glue'"},
        {{.param = "length", .layer = "core", .values = "0.1"}, "--layer applies to --param thickness only"},
        {{.param = "bogus", .values = "1"}, "unknown --param 'bogus'; expected length, position, thickness, core or set"},
        {{.param = "position", .anchor = 1, .values = "0.5"}, "--anchor applies to --param length only"},
        {{.param = "position", .scale = "beam.width", .values = "0.5"}, "--scale applies to --param length only"},
        {{.param = "length", .scale = "name", .values = "0.2"}, "holds 'hostile', not a positive number"},
        {{.param = "length", .scale = "patches[0].span", .values = "0.2"}, "must name a number"},
        {{.param = "length", .values = "0.1", .from = "0.1", .to = "0.2"}, "either --values or --from"},
        {{.param = "length", .from = "0.1"}, "--from and --to go together"},
        {{.param = "length"}, "give the values"},
        {{.param = "length", .patch = 1, .values = "0.1"}, "no patch 2: t.yaml has 1 patch"},
        {{.param = "core", .from = "ISD112", .to = "C-1002-01"}, "--param core takes names"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        hda_sweep s;
        int rc = hda_sweep_new(cfg, &plugins, unit_datadir(), &cases[k].spec, &s);
        const int says = strstr(hda_errmsg(), cases[k].says) != NULL;
        if (rc != HDA_EINPUT || !says)
            fprintf(stderr, "  case %zu: status %d, '%s', want '%s'\n", k, rc, hda_errmsg(),
                    cases[k].says);
        CU_ASSERT_EQUAL(rc, HDA_EINPUT);
        CU_ASSERT(says);
        hda_sweep_free(&s);
    }
    hda_config_free(cfg);
}

/* Value parsing: each bad value named with its option and position. */
static void test_bad_values(void)
{
    hda_config *cfg = load(base);
    CU_ASSERT_PTR_NOT_NULL_FATAL(cfg);
    char many[2000] = "0.1";
    for (int i = 0; i < 200; i++)
        strcat(many, ",0.1");
    static char longv[300];
    memset(longv, 'x', sizeof longv - 1);
    const struct {
        hda_sweep_spec spec;
        const char *says;
    } cases[] = {
        {{.param = "length", .values = "0.1,,0.3"}, "--values: value 2 of '0.1,,0.3' is empty"},
        {{.param = "length", .values = "0.1, "}, "--values: value 2 of '0.1, ' is empty"},
        {{.param = "length", .values = "0.1,3MPa"}, "--values: '3MPa' is not a patch length (x/L, or a length such as '40 mm'): unit 'MPa' is a pressure, expected a length"},
        {{.param = "length", .values = "1.5"}, "patch length 1.5 is longer than the beam"},
        {{.param = "length", .values = "-0.1"}, "is not positive"},
        {{.param = "position", .values = "0.95"}, "patch position 0.95 puts the 57.4 mm patch off the beam"},
        {{.param = "position", .values = "abc"}, "--values: 'abc' is not a patch position"},
        {{.param = "thickness", .values = "2 kHz"}, "--values: '2 kHz' is not a layer thickness"},
        {{.param = "thickness", .values = "5 m"}, "--values: '5 m' is not a layer thickness"},
        {{.param = "thickness", .from = "0.1 mm", .to = "nonsense"}, "--to: 'nonsense' is not a layer thickness"},
        {{.param = "length", .values = many}, "--values: at most 200 values, got 201"},
        {{.param = "set", .key = "beam.width", .values = longv}, "--values: value 1 is longer than 159 characters"},
        {{.param = "set", .key = "beam.width", .from = "1 mm", .to = "2 m"}, "--from '1 mm' and --to '2 m' have different units"},
        {{.param = "set", .key = "beam.width", .from = "a", .to = "2"}, "--from and --to must be numbers"},
        {{.param = "length", .from = "0.1", .to = "0.2", .points = 201}, "--points expects a whole number from 2 to 200, got 201"},
        {{.param = "length", .values = "0.1", .modes = "0"}, "--modes expects modes from 1 to 20"},
        {{.param = "length", .values = "0.1", .modes = "1,1"}, "--modes: mode 1 is listed twice in '1,1'"},
        {{.param = "length", .values = "0.1", .modes = "3-1"}, "--modes expects modes"},
        {{.param = "length", .values = "0.1", .modes = "1,"}, "--modes expects modes"},
        {{.param = "length", .values = "0.1", .modes = "1-21"}, "--modes expects modes"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        hda_sweep s;
        int rc = hda_sweep_new(cfg, &plugins, unit_datadir(), &cases[k].spec, &s);
        const int says = strstr(hda_errmsg(), cases[k].says) != NULL;
        if (rc != HDA_EINPUT || !says || !s.usage_error)
            fprintf(stderr, "  case %zu: status %d, '%s', want '%s'\n", k, rc, hda_errmsg(),
                    cases[k].says);
        CU_ASSERT_EQUAL(rc, HDA_EINPUT);
        CU_ASSERT(says);
        CU_ASSERT(s.usage_error);
        hda_sweep_free(&s);
    }
    /* Good values: numbers and spans as documented. */
    hda_sweep s;
    hda_sweep_spec ok = {.param = "length", .values = "0.1; 57.36 mm", .anchor = -1};
    CU_ASSERT_EQUAL_FATAL(hda_sweep_new(cfg, &plugins, unit_datadir(), &ok, &s), HDA_OK);
    CU_ASSERT_EQUAL(s.nvalue, 2);
    CU_ASSERT_DOUBLE_EQUAL(s.value[1].x, 0.2, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(s.value[1].span[0], 0.433, 1e-12); /* --anchor start */
    CU_ASSERT_DOUBLE_EQUAL(s.value[1].span[1], 0.633, 1e-12);
    hda_sweep_free(&s);
    hda_sweep_spec th = {.param = "thickness", .layer = "constraining", .from = "0.25 mm",
                         .to = "1 mm", .points = 4};
    CU_ASSERT_EQUAL_FATAL(hda_sweep_new(cfg, &plugins, unit_datadir(), &th, &s), HDA_OK);
    CU_ASSERT_STRING_EQUAL(s.value[1].text, "0.5 mm");
    CU_ASSERT_STRING_EQUAL(s.unit, "m");
    char label[200];
    hda_sweep_value_label(&s, 3, label, sizeof label);
    CU_ASSERT_STRING_EQUAL(label, "constraining thickness 1 mm");
    hda_sweep_free(&s);
    hda_config_free(cfg);
}

/* The points on 1 and on 3 threads: the same bits, notes and masses. */
static void test_jobs(void)
{
    hda_config *cfg = load(base);
    CU_ASSERT_PTR_NOT_NULL_FATAL(cfg);
    hda_sweep s[2];
    hda_sweep_spec spec = {.param = "length", .from = "0.05", .to = "0.6", .points = 9};
    for (int j = 0; j < 2; j++) {
        CU_ASSERT_EQUAL_FATAL(hda_sweep_new(cfg, &plugins, unit_datadir(), &spec, &s[j]), HDA_OK);
        const hda_sweep_run_opts ro = {j == 0 ? 1 : 3, 0, NULL, NULL, NULL};
        int failed = 0;
        CU_ASSERT_EQUAL_FATAL(hda_sweep_run(&s[j], &ro, &failed), HDA_OK);
        CU_ASSERT_EQUAL(failed, -1);
    }
    int same = 1, computed = 0;
    for (int i = 0; i < s[0].nvalue; i++) {
        same &= !memcmp(&s[0].point[i].mass, &s[1].point[i].mass, sizeof(double));
        for (int k = 0; k < s[0].nmode; k++) {
            const hda_sweep_cell *a = &s[0].point[i].cell[k], *b = &s[1].point[i].cell[k];
            same &= a->has_hp == b->has_hp && a->has_mse == b->has_mse &&
                    !memcmp(&a->hp, &b->hp, sizeof a->hp) && !memcmp(&a->mse, &b->mse, sizeof a->mse) &&
                    !memcmp(&a->f, &b->f, sizeof a->f);
            computed += a->has_hp;
        }
        const char *na = s[0].point[i].notes, *nb = s[1].point[i].notes;
        same &= (!na && !nb) || (na && nb && !strcmp(na, nb));
    }
    CU_ASSERT(same);
    if (computed < 12)
        fprintf(stderr, "  only %d half-power loss factors computed of 18\n", computed);
    CU_ASSERT(computed >= 12);
    /* longer patches damp mode 1 more (the sweep moves the numbers) */
    CU_ASSERT(s[0].point[8].cell[0].hp > s[0].point[0].cell[0].hp);
    hda_sweep_free(&s[0]);
    hda_sweep_free(&s[1]);
    hda_config_free(cfg);
}

static const unit_test tests[] = {
    {"key paths rewritten, hostile ones too", test_key_paths},
    {"bad requests refused with the reason", test_bad_requests},
    {"bad values refused, named", test_bad_values},
    {"one thread and three: the same points", test_jobs},
    {NULL, NULL}};

int main(void)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char file[512];
    snprintf(file, sizeof file, "%s/lib/hda/plugins/cld.so", build);
    if (hda_plugins_load_file(&plugins, file) != HDA_OK) {
        fprintf(stderr, "test_sweep: %s\n", hda_errmsg());
        return 1;
    }
    hda_set_verbosity(-1);
    int rc = unit_run("sweep", tests);
    hda_plugins_unload(&plugins);
    return rc;
}
