/* Configs, located YAML nodes and the material library: every class of input
 * error with its exact file:line:column and key path, the defaults, and the
 * complex moduli of each material model. */
#include <complex.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "hda/hda.h"
#include "unit.h"

/* A valid beam occupying lines 1-7; tests append from line 8 on. */
#define BEAM                                                                             \
    "hda: 1\n"                                                                           \
    "beam:\n"                                                                            \
    "  length: 286.8 mm\n"                                                               \
    "  width: 40 mm\n"                                                                   \
    "  thickness: 2 mm\n"                                                                \
    "  material: Al-6082\n"                                                              \
    "  boundary: clamped-free\n"

/* The beam with one key's line replaced (for beam-level errors on line 4+). */
#define BEAM_WITH(length, width, thickness, material, boundary)                          \
    "hda: 1\n"                                                                           \
    "beam:\n"                                                                            \
    "  length: " length "\n"                                                             \
    "  width: " width "\n"                                                               \
    "  thickness: " thickness "\n"                                                       \
    "  material: " material "\n"                                                         \
    "  boundary: " boundary "\n"

/* Loads yaml (named t.yaml) with the shipped library; the caller frees. */
static hda_config *load(const char *yaml)
{
    hda_config *cfg = NULL;
    int rc = hda_config_load_string(yaml, "t.yaml", unit_datadir(), &cfg);
    if (rc)
        fprintf(stderr, "  unexpected failure: %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    return cfg;
}

/* Checks that yaml fails with HDA_EINPUT, that the message starts with where
 * ("t.yaml:4:10: beam.width: ") and that what follows somewhere after it. */
static void fails(const char *yaml, const char *where, const char *what, int line)
{
    hda_config *cfg = NULL;
    int rc = hda_config_load_string(yaml, "t.yaml", unit_datadir(), &cfg);
    const char *msg = hda_errmsg();
    int at = strncmp(msg, where, strlen(where)) == 0;
    int says = at && strstr(msg + strlen(where), what) != NULL;
    if (rc != HDA_EINPUT || !at || !says)
        fprintf(stderr, "  test_config.c:%d: status %d, message\n    \"%s\"\n  want \"%s...%s\"\n",
                line, rc, msg, where, what);
    CU_ASSERT_EQUAL(rc, HDA_EINPUT);
    CU_ASSERT_PTR_NULL(cfg);
    CU_ASSERT(at);
    CU_ASSERT(says);
    hda_config_free(cfg);
}
#define FAILS(yaml, where, what) fails((yaml), (where), (what), __LINE__)

/* ---- Valid configs -------------------------------------------------------- */

static const char full[] =
    "hda: 1\n"
    "name: Paper example cantilever\n"
    "materials:\n"
    "  my-steel: {youngs_modulus: 207 GPa, density: 7850, loss_factor: 0.001}\n"
    "  my-core:  {model: constant, shear_modulus: 0.69 MPa, loss_factor: 0.6, density: 968}\n"
    "transducers:\n"
    "  my-pzt: {length: 40 mm}\n"
    "beam:\n"
    "  length: 286.8 mm\n"
    "  width: 40 mm\n"
    "  thickness: 2 mm\n"
    "  material: Al-6082\n"
    "  boundary: clamped-free\n"
    "mesh:\n"
    "  elements: 120\n"
    "analysis:\n"
    "  modes: 4\n"
    "  temperature: 25 degC\n"
    "  force_at: 0.03\n"
    "  response_at: 0.95\n"
    "  band: [2 Hz, 2 kHz]\n"
    "  peaks: energy\n"
    "  peak_energy: 0.85\n"
    "patches:\n"
    "  - method: cld\n"
    "    span: [0.38, 0.64]\n"
    "    core: {material: ISD112, thickness: 0.254 mm}\n"
    "    constraining: {material: Al-6082, thickness: 0.5 mm}\n"
    "  - method: piezo-ad\n"
    "    span: [17.208 mm, 0.26]\n"
    "    transducer: P-876.A12\n"
    "    controller: {law: ppf, mode: 1, cutoff: 23.8 Hz, gain: 4, damping: 0.3}\n"
    "design:\n"
    "  targets: [1, 2, 3]\n"
    "  rulebook: paper-2021\n"
    "  budget: 8 g\n"
    "  amplitude: {1: 1 mm, 2: 0.3 mm}\n"
    "  methods:\n"
    "    cld:\n"
    "      cores: [ISD113, ISD112, C-1002-01, C-1002-03]\n";

static void test_full_config(void)
{
    hda_config *cfg = load(full);
    CU_ASSERT_STRING_EQUAL(cfg->name, "Paper example cantilever");
    UNIT_REL(cfg->beam.length, 0.2868, 1e-14);
    UNIT_REL(cfg->beam.width, 0.040, 1e-14);
    UNIT_REL(cfg->beam.thickness, 0.002, 1e-14);
    CU_ASSERT_STRING_EQUAL(cfg->beam.material->name, "Al-6082");
    UNIT_REL(cfg->beam.material->youngs_modulus, 70e9, 1e-14);
    CU_ASSERT_EQUAL(cfg->beam.bc[0], HDA_BC_CLAMPED);
    CU_ASSERT_EQUAL(cfg->beam.bc[1], HDA_BC_FREE);
    CU_ASSERT_EQUAL(hda_node_line(cfg->beam.node), 9);
    CU_ASSERT_EQUAL(cfg->mesh.elements, 120);
    CU_ASSERT_EQUAL(cfg->analysis.modes, 4);
    UNIT_REL(cfg->analysis.temperature, 298.15, 1e-14);
    UNIT_REL(cfg->analysis.force_at, 0.03, 1e-14);
    UNIT_REL(cfg->analysis.response_at, 0.95, 1e-14);
    UNIT_REL(cfg->analysis.band[0], 2, 1e-14);
    UNIT_REL(cfg->analysis.band[1], 2000, 1e-14);
    CU_ASSERT_EQUAL(cfg->analysis.peak_def, HDA_PEAK_ENERGY);
    UNIT_REL(cfg->analysis.peak_energy, 0.85, 1e-14);

    CU_ASSERT_EQUAL_FATAL(cfg->npatch, 2);
    CU_ASSERT_STRING_EQUAL(cfg->patch[0].method, "cld");
    UNIT_REL(cfg->patch[0].span[0], 0.38, 1e-14);
    UNIT_REL(cfg->patch[0].span[1], 0.64, 1e-14);
    CU_ASSERT_STRING_EQUAL(cfg->patch[1].method, "piezo-ad");
    UNIT_REL(cfg->patch[1].span[0], 0.06, 1e-12);
    UNIT_REL(cfg->patch[1].span[1], 0.26, 1e-14);
    CU_ASSERT_STRING_EQUAL(cfg->patch[1].node.path, "patches[1]");
    CU_ASSERT_EQUAL(hda_node_line(cfg->patch[1].node), 29);

    /* What a plugin does with its patch: resolve the core by name. */
    hda_node core = hda_node_get(hda_node_get(cfg->patch[0].node, "core"), "material");
    CU_ASSERT_STRING_EQUAL(core.path, "patches[0].core.material");
    const hda_material *m = NULL;
    CU_ASSERT_EQUAL(hda_library_resolve(cfg->lib, core, 1, &m), HDA_OK);
    CU_ASSERT_PTR_EQUAL(m, hda_library_material(cfg->lib, "ISD112"));
    double thick = 0;
    CU_ASSERT_EQUAL(hda_cfg_number(hda_node_get(cfg->patch[0].node, "core"), "thickness",
                                   HDA_DIM_LENGTH, HDA_REQUIRED | HDA_POSITIVE, &thick),
                    HDA_OK);
    UNIT_REL(thick, 0.254e-3, 1e-14);

    CU_ASSERT(cfg->design.present);
    CU_ASSERT_EQUAL(cfg->design.ntarget, 3);
    CU_ASSERT_EQUAL(cfg->design.target[0], 1);
    CU_ASSERT_EQUAL(cfg->design.target[2], 3);
    CU_ASSERT_STRING_EQUAL(cfg->design.rulebook, "paper-2021");
    CU_ASSERT_EQUAL(cfg->design.budget_transducer, 0);
    UNIT_REL(cfg->design.budget_kg, 0.008, 1e-14);
    UNIT_REL(cfg->design.amplitude[1], 1e-3, 1e-14);
    UNIT_REL(cfg->design.amplitude[2], 0.3e-3, 1e-14);
    CU_ASSERT_EQUAL(cfg->design.amplitude[3], 0);
    CU_ASSERT_EQUAL(hda_node_kind_of(cfg->design.methods), HDA_NODE_MAP);
    CU_ASSERT_STRING_EQUAL(cfg->design.methods.path, "design.methods");
    CU_ASSERT_EQUAL(hda_node_len(hda_node_get(hda_node_get(cfg->design.methods, "cld"),
                                              "cores")), 4);

    /* The config's own library entries sit beside the shipped ones. */
    const hda_material *ms = hda_library_material(cfg->lib, "my-steel");
    CU_ASSERT_PTR_NOT_NULL_FATAL(ms);
    UNIT_REL(ms->youngs_modulus, 207e9, 1e-14);
    UNIT_REL(ms->loss_factor, 1e-3, 1e-14);
    CU_ASSERT_STRING_EQUAL(ms->source, "");
    const hda_material *mc = hda_library_material(cfg->lib, "my-core");
    CU_ASSERT_PTR_NOT_NULL_FATAL(mc);
    CU_ASSERT_EQUAL(mc->model, HDA_VE_CONSTANT);
    UNIT_REL(mc->youngs_modulus, 3 * 0.69e6, 1e-14);
    CU_ASSERT(hda_node_present(hda_library_transducer(cfg->lib, "P-876.A12")));
    hda_node mine = hda_library_transducer(cfg->lib, "my-pzt");
    CU_ASSERT_EQUAL(hda_node_line(mine), 7);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_library_transducer_names(cfg->lib),
                                  "P-876.A12, PIC255-plate, PZT-5A-plate, my-pzt"));
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_library_material_names(cfg->lib), "my-steel, my-core"));
    CU_ASSERT(!hda_node_present(hda_library_transducer(cfg->lib, "P-999")));
    CU_ASSERT_PTR_NULL(hda_library_material(cfg->lib, "P-999"));
    hda_config_free(cfg);
}

static void test_defaults(void)
{
    hda_config *cfg = load(BEAM);
    CU_ASSERT_STRING_EQUAL(cfg->name, "t");
    CU_ASSERT_EQUAL(cfg->analysis.modes, 4);
    UNIT_REL(cfg->analysis.temperature, 293.15, 1e-15);
    UNIT_REL(cfg->analysis.force_at, 0.02, 1e-15);
    UNIT_REL(cfg->analysis.response_at, 1.0, 1e-15);
    UNIT_REL(cfg->analysis.band[0], 1, 1e-15);
    UNIT_REL(cfg->analysis.band[1], 1000, 1e-15);
    CU_ASSERT_EQUAL(cfg->analysis.peak_def, HDA_PEAK_LOBE);
    UNIT_REL(cfg->analysis.peak_energy, 0.9, 1e-15);
    CU_ASSERT(cfg->mesh.elements >= 16);
    CU_ASSERT_EQUAL(cfg->npatch, 0);
    CU_ASSERT_PTR_NULL(cfg->patch);
    CU_ASSERT_EQUAL(cfg->design.present, 0);
    CU_ASSERT_EQUAL(cfg->design.ntarget, 4);
    CU_ASSERT_EQUAL(cfg->design.target[3], 4);
    CU_ASSERT_STRING_EQUAL(cfg->design.rulebook, "paper-2020");
    CU_ASSERT_EQUAL(cfg->design.budget_transducer, 1);
    CU_ASSERT(!hda_node_present(cfg->design.methods));
    hda_config_free(cfg);

    /* Modes drive the default targets and the default mesh. */
    cfg = load(BEAM "analysis: {modes: 7}\ndesign: {rulebook: paper-2020}\n");
    CU_ASSERT_EQUAL(cfg->design.ntarget, 7);
    CU_ASSERT(cfg->design.present);
    CU_ASSERT(cfg->mesh.elements >= 28);
    hda_config_free(cfg);
}

static void test_spans_and_boundaries(void)
{
    hda_config *cfg = load(BEAM_WITH("400 mm", "40 mm", "2 mm", "steel", "pinned-sliding")
                           "patches:\n"
                           "  - {method: cld, span: [100 mm, 20 cm]}\n"
                           "  - {method: cld, span: [0, 400 mm]}\n"
                           "  - {method: x, span: [0.5, 1]}\n");
    CU_ASSERT_EQUAL(cfg->beam.bc[0], HDA_BC_PINNED);
    CU_ASSERT_EQUAL(cfg->beam.bc[1], HDA_BC_SLIDING);
    CU_ASSERT_EQUAL_FATAL(cfg->npatch, 3);
    UNIT_REL(cfg->patch[0].span[0], 0.25, 1e-14);
    UNIT_REL(cfg->patch[0].span[1], 0.5, 1e-14);
    CU_ASSERT_EQUAL(cfg->patch[1].span[0], 0);
    CU_ASSERT_EQUAL(cfg->patch[1].span[1], 1);
    UNIT_REL(cfg->beam.material->youngs_modulus, 207e9, 1e-14);
    hda_config_free(cfg);

    cfg = load(BEAM_WITH("1 m", "1 in", "1 mm", "Al-6061", "free-clamped"));
    CU_ASSERT_EQUAL(cfg->beam.bc[0], HDA_BC_FREE);
    CU_ASSERT_EQUAL(cfg->beam.bc[1], HDA_BC_CLAMPED);
    UNIT_REL(cfg->beam.width, 0.0254, 1e-14);
    hda_config_free(cfg);

    CU_ASSERT_STRING_EQUAL(hda_bc_name(HDA_BC_CLAMPED), "clamped");
    CU_ASSERT_STRING_EQUAL(hda_bc_name(HDA_BC_PINNED), "pinned");
    CU_ASSERT_STRING_EQUAL(hda_bc_name(HDA_BC_FREE), "free");
    CU_ASSERT_STRING_EQUAL(hda_bc_name(HDA_BC_SLIDING), "sliding");
    CU_ASSERT_STRING_EQUAL(hda_bc_name(HDA_BC_ROLLER), "roller");
    CU_ASSERT_STRING_EQUAL(hda_bc_name((hda_bc)9), "?");
}

/* ---- Supports: end kinds, clamp_holds, points on a support -------------- */

static const hda_bc all_kinds[5] = {HDA_BC_CLAMPED, HDA_BC_PINNED, HDA_BC_ROLLER, HDA_BC_FREE,
                                    HDA_BC_SLIDING};

/* Whether kind holds w (a point there is refused), as the tests expect it. */
static int kind_holds_w(hda_bc bc)
{
    return bc == HDA_BC_CLAMPED || bc == HDA_BC_PINNED || bc == HDA_BC_ROLLER;
}

/* The lines 1-7 of BEAM with boundary left-right, then extra from line 8. */
static void beam_yaml(char *buf, size_t len, hda_bc left, hda_bc right, const char *extra)
{
    snprintf(buf, len, "hda: 1\nbeam:\n  length: 286.8 mm\n  width: 40 mm\n  thickness: 2 mm\n"
                       "  material: Al-6082\n  boundary: %s-%s\n%s",
             hda_bc_name(left), hda_bc_name(right), extra);
}

static void test_support_kinds(void)
{
    /* Every pair of the five kinds parses back to itself, and the response
     * point defaults to the tip: the end free to move, else the mirror
     * image of the force point. */
    char yaml[512];
    for (int l = 0; l < 5; l++)
        for (int r = 0; r < 5; r++) {
            beam_yaml(yaml, sizeof yaml, all_kinds[l], all_kinds[r], "analysis: {force_at: 0.3}\n");
            hda_config *cfg = load(yaml);
            CU_ASSERT_EQUAL(cfg->beam.bc[0], all_kinds[l]);
            CU_ASSERT_EQUAL(cfg->beam.bc[1], all_kinds[r]);
            CU_ASSERT_EQUAL(cfg->beam.clamp_holds, HDA_CLAMP_BASE);
            const double want = !kind_holds_w(all_kinds[r])   ? 1.0
                                : !kind_holds_w(all_kinds[l]) ? 0.0
                                                              : 0.7;
            if (cfg->analysis.response_at != want)
                fprintf(stderr, "  %s-%s: response_at %g, want %g\n", hda_bc_name(all_kinds[l]),
                        hda_bc_name(all_kinds[r]), cfg->analysis.response_at, want);
            CU_ASSERT_EQUAL(cfg->analysis.response_at, want);
            hda_config_free(cfg);
        }
    /* Held at both ends with the default force point: x/L = 0.98. */
    hda_config *cfg = load(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "Al-6082", "pinned-roller"));
    UNIT_REL(cfg->analysis.response_at, 0.98, 1e-15);
    hda_config_free(cfg);
    /* A point given on an end that does not hold w is kept. */
    cfg = load(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "Al-6082", "sliding-free")
               "analysis: {force_at: 0, response_at: 1}\n");
    CU_ASSERT_EQUAL(cfg->analysis.force_at, 0.0);
    CU_ASSERT_EQUAL(cfg->analysis.response_at, 1.0);
    hda_config_free(cfg);
}

static void test_clamp_holds(void)
{
    hda_config *cfg = load(BEAM "  clamp_holds: all\n");
    CU_ASSERT_EQUAL(cfg->beam.clamp_holds, HDA_CLAMP_ALL);
    hda_beam bm = hda_beam_of_config(cfg);
    CU_ASSERT_EQUAL(bm.clamp_holds, HDA_CLAMP_ALL);
    hda_config_free(cfg);
    cfg = load(BEAM "  clamp_holds: base\n");
    CU_ASSERT_EQUAL(cfg->beam.clamp_holds, HDA_CLAMP_BASE);
    hda_config_free(cfg);
    /* No clamp to act on: a warning (kept off the test's output), not an
     * error. */
    hda_set_verbosity(-1);
    cfg = load(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "Al-6082", "pinned-roller")
               "  clamp_holds: all\n");
    hda_set_verbosity(0);
    CU_ASSERT_EQUAL(cfg->beam.clamp_holds, HDA_CLAMP_ALL);
    hda_config_free(cfg);
    CU_ASSERT_STRING_EQUAL(hda_clamp_holds_name(HDA_CLAMP_BASE), "base");
    CU_ASSERT_STRING_EQUAL(hda_clamp_holds_name(HDA_CLAMP_ALL), "all");
    CU_ASSERT_STRING_EQUAL(hda_clamp_holds_name((hda_clamp_holds)7), "?");

    FAILS(BEAM "  clamp_holds: everything\n", "t.yaml:8:16: beam.clamp_holds: ",
          "unknown clamp_holds 'everything'; expected base (a clamp grips the base beam only) "
          "or all (it grips every layer that reaches the clamped end)");
    FAILS(BEAM "  clamp_holds: All\n", "t.yaml:8:16: beam.clamp_holds: ",
          "unknown clamp_holds 'All'");
    FAILS(BEAM "  clamp_holds: [all]\n", "t.yaml:8:16: beam.clamp_holds: ",
          "expected a string, got a sequence");
    FAILS(BEAM "  clamp_holds:\n", "t.yaml:8:15: beam.clamp_holds: ", "expected a string");
}

static void test_points_on_supports(void)
{
    /* Each kind that holds w, at each end, refuses both points there; the
     * other end is free so that only the end under test is held. */
    char yaml[512], where[64];
    const char *const keys[2] = {"force_at", "response_at"};
    for (int k = 0; k < 5; k++) {
        if (!kind_holds_w(all_kinds[k]))
            continue;
        for (int end = 0; end < 2; end++)
            for (int key = 0; key < 2; key++) {
                char extra[64];
                snprintf(extra, sizeof extra, "analysis:\n  %s: %d\n", keys[key], end);
                beam_yaml(yaml, sizeof yaml, end ? HDA_BC_FREE : all_kinds[k],
                          end ? all_kinds[k] : HDA_BC_FREE, extra);
                snprintf(where, sizeof where, "t.yaml:9:%d: analysis.%s: ",
                         (int)strlen(keys[key]) + 5, keys[key]);
                char what[160];
                snprintf(what, sizeof what, "x/L = %d is the %s end, where the %s support holds "
                         "w = 0", end, end ? "right" : "left", hda_bc_name(all_kinds[k]));
                FAILS(yaml, where, what);
            }
    }
    /* The whole message, once for each point. */
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "Al-6082", "pinned-pinned")
          "analysis:\n  response_at: 1.0\n",
          "t.yaml:9:16: analysis.response_at: ",
          "x/L = 1 is the right end, where the pinned support holds w = 0, so the response "
          "there is zero at every frequency; expected a point off the supports, 0 < x/L < 1 "
          "on a pinned-pinned beam");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "Al-6082", "roller-free")
          "analysis:\n  force_at: 0.0\n",
          "t.yaml:9:13: analysis.force_at: ",
          "x/L = 0 is the left end, where the roller support holds w = 0, so a force there "
          "moves nothing; expected a point off the supports, 0 < x/L <= 1 on a roller-free "
          "beam");
    /* The default response point of a cantilever is its tip; written
     * explicitly on the clamp it is refused. */
    FAILS(BEAM "analysis:\n  response_at: 0\n", "t.yaml:9:16: analysis.response_at: ",
          "0 < x/L <= 1 on a clamped-free beam");
}

static void test_overrides_and_inline(void)
{
    hda_config *cfg = load("hda: 1\n"
                           "materials:\n"
                           "  Al-6082: {youngs_modulus: 71 GPa, density: 2710}\n"
                           "beam:\n"
                           "  length: 1 m\n"
                           "  width: 1 cm\n"
                           "  thickness: 1 mm\n"
                           "  material: {youngs_modulus: 3 GPa, density: 1200, loss_factor: 0.02}\n"
                           "  boundary: free-free\n");
    const hda_material *al = hda_library_material(cfg->lib, "Al-6082");
    UNIT_REL(al->youngs_modulus, 71e9, 1e-14);
    UNIT_REL(al->density, 2710, 1e-14);
    CU_ASSERT_EQUAL(al->loss_factor, 0);
    const hda_material *b = cfg->beam.material;
    UNIT_REL(b->youngs_modulus, 3e9, 1e-14);
    CU_ASSERT_STRING_EQUAL(b->name, "beam.material");
    /* Resolving the same inline node again gives the same material. */
    const hda_material *again = NULL;
    CU_ASSERT_EQUAL(hda_library_resolve(cfg->lib, hda_node_get(cfg->beam.node, "material"), 0,
                                        &again), HDA_OK);
    CU_ASSERT_PTR_EQUAL(again, b);
    /* ... and asking for a viscoelastic one from it is refused. */
    CU_ASSERT_EQUAL(hda_library_resolve(cfg->lib, hda_node_get(cfg->beam.node, "material"), 1,
                                        &again), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "t.yaml:8:13: beam.material: expected a "
                                                "viscoelastic material"));
    /* A core asked for by a name that is elastic. */
    hda_node name = hda_node_get(hda_node_get(hda_doc_root(cfg->doc), "beam"), "boundary");
    CU_ASSERT_EQUAL(hda_library_resolve(cfg->lib, name, 1, &again), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "t.yaml:9:13: beam.boundary: unknown material "
                                                "'free-free'; available viscoelastic "
                                                "materials: ISD112-master, ISD112-zener"));
    hda_config_free(cfg);
}

static void test_config_file(void)
{
    char path[] = "/tmp/hda-test-config-XXXXXX";
    int fd = mkstemp(path);
    CU_ASSERT_FATAL(fd >= 0);
    const char text[] = BEAM "mesh: {elements: 4}\n";
    CU_ASSERT_EQUAL(write(fd, text, sizeof text - 1), (ssize_t)(sizeof text - 1));
    close(fd);
    hda_config *cfg = NULL;
    CU_ASSERT_EQUAL(hda_config_load(path, unit_datadir(), &cfg), HDA_EINPUT);
    char want[128];
    snprintf(want, sizeof want, "%s:8:18: mesh.elements: mesh too coarse", path);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), want));
    unlink(path);

    CU_ASSERT_EQUAL(hda_config_load(path, unit_datadir(), &cfg), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "cannot open"));
    CU_ASSERT_PTR_NULL(cfg);

    CU_ASSERT_EQUAL(hda_config_load_string(BEAM, "t.yaml", "/nonexistent-hda", &cfg),
                    HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "cannot open '/nonexistent-hda/materials.yaml': "
                                         "No such file or directory");
    /* Without a data directory only the config's own materials exist. */
    CU_ASSERT_EQUAL(hda_config_load_string(BEAM, "t.yaml", NULL, &cfg), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "unknown material 'Al-6082'; available "
                                                "elastic materials: (none)"));
}

/* ---- Error classes -------------------------------------------------------- */

static void test_yaml_syntax(void)
{
    FAILS("hda: 1\nbeam:\n  length: 1\n width: 2\n", "t.yaml:4:2: YAML syntax error: ",
          "did not find expected key while parsing a block mapping");
    FAILS("hda: 1\nbeam: {length: 1\n", "t.yaml:3:1: YAML syntax error: ",
          "did not find expected ',' or '}' while parsing a flow mapping");
    FAILS("hda: 1\nname: \"open\n", "t.yaml:", "YAML syntax error: ");
    FAILS("hda: 1\nname: \xc3\x28 x\n", "t.yaml:2:8: YAML syntax error: ",
          "invalid trailing UTF-8 octet");
    FAILS("hda: 1\n---\nhda: 2\n", "t.yaml:3:1: ", "a second YAML document");
    FAILS("", "t.yaml: ", "the config is empty");
    FAILS("# nothing\n", "t.yaml: ", "the config is empty");
    FAILS("hda: 1\nbeam: &b {x: *b}\n", "t.yaml:2:7: beam.x: ", "an alias refers to a node "
                                                              "that contains it");
    FAILS("hda: 1\n? [a]\n: 2\n", "t.yaml:2:3: ", "a mapping key must be plain text");
    FAILS("hda: 1\nname: \"a\\0b\"\n", "t.yaml:2:7: name: ", "NUL character");
}

static void test_duplicate_keys(void)
{
    FAILS(BEAM "  width: 30 mm\n", "t.yaml:8:3: beam.width: ",
          "duplicate key 'width' (first given at line 4)");
    FAILS(BEAM "hda: 1\n", "t.yaml:8:1: hda: ", "duplicate key 'hda' (first given at line 1)");
    FAILS(BEAM "patches:\n  - {method: cld, span: [0, 1], method: x}\n",
          "t.yaml:9:33: patches[0].method: ", "duplicate key 'method'");
}

static void test_unknown_keys(void)
{
    FAILS(BEAM "colour: red\n", "t.yaml:8:1: colour: ",
          "unknown key 'colour'; allowed keys: hda, name, materials, transducers, beam, "
          "mesh, analysis, patches, design");
    FAILS(BEAM "  colour: red\n", "t.yaml:8:3: beam.colour: ",
          "unknown key 'colour'; allowed keys: length, width, thickness, material, boundary, "
          "clamp_holds");
    FAILS(BEAM "  Width: 3 mm\n", "t.yaml:8:3: beam.Width: ", "did you mean 'width'?");
    FAILS(BEAM "mesh:\n  elements: 40\n  order: 3\n", "t.yaml:10:3: mesh.order: ",
          "allowed keys: elements");
    FAILS(BEAM "analysis:\n  modes: 3\n  temprature: 20 degC\n",
          "t.yaml:10:3: analysis.temprature: ", "unknown key 'temprature'");
    FAILS(BEAM "design:\n  target: [1]\n", "t.yaml:9:3: design.target: ",
          "allowed keys: targets, rulebook, budget, amplitude, methods");
    FAILS(BEAM "materials:\n  m: {youngs_modulus: 1 GPa, density: 1, colour: red}\n",
          "t.yaml:9:42: materials.m.colour: ",
          "allowed keys: youngs_modulus, density, loss_factor, poisson, source");
    FAILS(BEAM "materials:\n"
               "  m:\n"
               "    model: master-curve\n"
               "    density: 1000\n"
               "    frequency: [1 Hz, 10 Hz]\n"
               "    storage_modulus: [1 MPa, 2 MPa]\n"
               "    loss_modulus: [1 MPa, 2 MPa]\n"
               "    shift: {temperature: [0 degC, 10 degC], aT: [1, 2]}\n",
          "t.yaml:15:45: materials.m.shift.aT: ", "allowed keys: temperature, a_T");
}

static void test_wrong_types(void)
{
    FAILS(BEAM_WITH("286.8 mm", "{a: 1}", "2 mm", "Al-6082", "clamped-free"),
          "t.yaml:4:10: beam.width: ", "expected a length (number and unit), got a mapping");
    FAILS(BEAM_WITH("286.8 mm", "wide", "2 mm", "Al-6082", "clamped-free"),
          "t.yaml:4:10: beam.width: ", "'wide' is not a number, expected a length");
    FAILS(BEAM_WITH("286.8 mm", "3 Hz", "2 mm", "Al-6082", "clamped-free"),
          "t.yaml:4:10: beam.width: ", "unit 'Hz' is a frequency, expected a length");
    FAILS(BEAM_WITH("286.8 mm", "", "2 mm", "Al-6082", "clamped-free"),
          "t.yaml:4:9: beam.width: ", "got nothing");
    FAILS(BEAM_WITH("[1, 2]", "40 mm", "2 mm", "Al-6082", "clamped-free"),
          "t.yaml:3:11: beam.length: ", "got a sequence");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "[Al]", "clamped-free"),
          "t.yaml:6:13: beam.material: ", "expected a material name or a mapping");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "Al-6082", "{left: clamped}"),
          "t.yaml:7:13: beam.boundary: ", "expected a string, got a mapping");
    FAILS("hda: 1\nbeam: [1, 2]\n", "t.yaml:2:7: beam: ",
          "expected a mapping with keys length, width, thickness, material, boundary, "
          "clamp_holds, got a sequence");
    FAILS("[1, 2]\n", "t.yaml:1:1: ", "expected a mapping with keys hda, name");
    FAILS(BEAM "analysis:\n  modes: 4.5\n", "t.yaml:9:10: analysis.modes: ",
          "expected the number of modes (a whole number), got '4.5'");
    FAILS(BEAM "analysis: 3\n", "t.yaml:8:11: analysis: ", "got '3'");
    FAILS(BEAM "patches: {method: cld}\n", "t.yaml:8:10: patches: ",
          "expected a sequence of patches");
    FAILS(BEAM "patches:\n  - cld\n", "t.yaml:9:5: patches[0]: ", "expected a patch");
    FAILS(BEAM "patches:\n  - {method: cld, span: 0.5}\n", "t.yaml:9:25: patches[0].span: ",
          "expected two positions [start, end]");
    FAILS(BEAM "patches:\n  - {method: [cld], span: [0, 1]}\n",
          "t.yaml:9:14: patches[0].method: ", "expected a string, got a sequence");
    FAILS(BEAM "patches:\n  - {method: cld, span: [0.1, wide]}\n",
          "t.yaml:9:31: patches[0].span[1]: ", "expected a position (x/L, or a length");
    FAILS(BEAM "design:\n  methods: [cld]\n", "t.yaml:9:12: design.methods: ",
          "expected a mapping of method names to their settings, got a sequence");
    FAILS(BEAM "design:\n  targets: {1: 2}\n", "t.yaml:9:12: design.targets: ",
          "expected a list of mode numbers");
    FAILS(BEAM "materials: [a]\n", "t.yaml:8:12: materials: ",
          "expected a mapping of material names to entries, got a sequence");
    FAILS(BEAM "materials:\n  m: 3\n", "t.yaml:9:6: materials.m: ",
          "expected a material entry (a mapping), got '3'");
    FAILS(BEAM "transducers:\n  t: [1]\n", "t.yaml:9:6: transducers.t: ",
          "expected a transducer entry (a mapping), got a sequence");
    FAILS("hda: one\n", "t.yaml:1:6: hda: ", "expected the schema version (a whole number)");
}

static void test_missing_keys(void)
{
    FAILS("hda: 1\nbeam:\n  length: 1 m\n  thickness: 2 mm\n  material: Al-6082\n"
          "  boundary: clamped-free\n",
          "t.yaml:3:3: beam: ", "missing required key 'width'");
    FAILS("hda: 1\nbeam:\n  length: 1 m\n  width: 2 mm\n  thickness: 2 mm\n"
          "  boundary: clamped-free\n",
          "t.yaml:3:3: beam: ", "missing required key 'material'");
    FAILS("hda: 1\nbeam:\n  length: 1 m\n  width: 2 mm\n  thickness: 2 mm\n"
          "  material: steel\n",
          "t.yaml:3:3: beam: ", "missing required key 'boundary'");
    FAILS("hda: 1\nname: x\n", "t.yaml:1:1: ", "missing required key 'beam'");
    FAILS("name: x\n", "t.yaml:1:1: ", "missing required key 'hda' (the schema version");
    FAILS(BEAM "patches:\n  - span: [0.5, 0.6]\n", "t.yaml:9:5: patches[0]: ",
          "missing required key 'method'");
    FAILS(BEAM "patches:\n  - method: cld\n  - method: cld\n    core: {}\n",
          "t.yaml:9:5: patches[0]: ", "missing required key 'span'");
    FAILS(BEAM "materials:\n  m: {density: 1000}\n", "t.yaml:9:6: materials.m: ",
          "missing required key 'youngs_modulus'");
    FAILS(BEAM "materials:\n  m: {model: constant, density: 1000, loss_factor: 1}\n",
          "t.yaml:9:6: materials.m: ", "missing required key 'shear_modulus'");
    FAILS(BEAM "materials:\n  m: {shear_modulus: 1 MPa, density: 1000}\n",
          "t.yaml:9:6: materials.m: ", "a viscoelastic material needs 'model:'");
}

static void test_non_physical(void)
{
    FAILS(BEAM_WITH("0", "40 mm", "2 mm", "Al-6082", "clamped-free"),
          "t.yaml:3:11: beam.length: ", "must be positive, got '0'");
    FAILS(BEAM_WITH("-286.8 mm", "40 mm", "2 mm", "Al-6082", "clamped-free"),
          "t.yaml:3:11: beam.length: ", "must be positive, got '-286.8 mm'");
    FAILS(BEAM_WITH("286.8 mm", "-40 mm", "2 mm", "Al-6082", "clamped-free"),
          "t.yaml:4:10: beam.width: ", "must be positive, got '-40 mm'");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "0 mm", "Al-6082", "clamped-free"),
          "t.yaml:5:14: beam.thickness: ", "must be positive, got '0 mm'");
    FAILS(BEAM "patches:\n  - method: cld\n    span: [0.5, 1.2]\n",
          "t.yaml:10:17: patches[0].span[1]: ", "position 1.2 lies outside the beam");
    FAILS(BEAM "patches:\n  - method: cld\n    span: [-0.1, 0.2]\n",
          "t.yaml:10:12: patches[0].span[0]: ", "must lie between 0 and 1");
    FAILS(BEAM "patches:\n  - method: cld\n    span: [0.5, 300 mm]\n",
          "t.yaml:10:17: patches[0].span[1]: ",
          "position 300 mm lies outside the beam (0 to 286.8 mm)");
    FAILS(BEAM "patches:\n  - {method: cld, span: [0, 0.1]}\n"
               "  - method: cld\n    span: [0.64, 0.38]\n",
          "t.yaml:11:11: patches[1].span: ",
          "a span must run from start to end along the beam, got 0.64 to 0.38");
    FAILS(BEAM "patches:\n  - {method: cld, span: [0.3, 0.3]}\n",
          "t.yaml:9:25: patches[0].span: ", "must run from start to end");
    FAILS(BEAM "patches:\n  - {method: cld, span: [0.1, 0.2, 0.3]}\n",
          "t.yaml:9:25: patches[0].span: ", "expected two positions");
    FAILS(BEAM "mesh: {elements: 10}\n", "t.yaml:8:18: mesh.elements: ",
          "mesh too coarse: 10 elements for 4 modes; at least 16 are needed");
    FAILS(BEAM "analysis: {modes: 1}\nmesh: {elements: 7}\n", "t.yaml:9:18: mesh.elements: ",
          "mesh too coarse: 7 elements for 1 mode; at least 8 are needed");
    FAILS(BEAM "mesh: {elements: 0}\n", "t.yaml:8:18: mesh.elements: ", "between 1 and");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "unobtainium", "clamped-free"),
          "t.yaml:6:13: beam.material: ",
          "unknown material 'unobtainium'; available elastic materials: Al-6082, Al-6061, "
          "steel, 3M-2552-foil");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "ISD112", "clamped-free"),
          "t.yaml:6:13: beam.material: ",
          "material 'ISD112' is viscoelastic; expected an elastic material");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "{model: constant, shear_modulus: 1 MPa, "
                                                  "loss_factor: 1, density: 1000}",
                    "clamped-free"),
          "t.yaml:6:13: beam.material: ", "expected an elastic material");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "Al-6082", "clamped-fixed"),
          "t.yaml:7:13: beam.boundary: ",
          "unknown boundary 'clamped-fixed'; expected <left>-<right> with each side clamped, "
          "pinned, roller, free or sliding");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "Al-6082", "clamped"),
          "t.yaml:7:13: beam.boundary: ", "unknown boundary 'clamped'");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "2 mm", "Al-6082", "free-free-free"),
          "t.yaml:7:13: beam.boundary: ", "unknown boundary");
    FAILS("hda: 2\nbeam: {}\n", "t.yaml:1:6: hda: ", "unsupported schema version 2");
}

static void test_analysis_values(void)
{
    FAILS(BEAM "analysis:\n  temperature: 20\n", "t.yaml:9:16: analysis.temperature: ",
          "write e.g. \"20 degC\"");
    FAILS(BEAM "analysis:\n  modes: 0\n", "t.yaml:9:10: analysis.modes: ",
          "must lie between 1 and 20, got 0");
    FAILS(BEAM "analysis:\n  modes: 21\n", "t.yaml:9:10: analysis.modes: ",
          "must lie between 1 and 20, got 21 (more would take hda analyze and hda design "
          "beyond seconds)");
    FAILS(BEAM "analysis:\n  force_at: 1.5\n", "t.yaml:9:13: analysis.force_at: ",
          "must lie between 0 and 1, got '1.5'");
    FAILS(BEAM "analysis:\n  response_at: 200 mm\n", "t.yaml:9:16: analysis.response_at: ",
          "unit 'mm' is a length, expected a plain number");
    FAILS(BEAM "analysis:\n  band: [100 Hz, 10 Hz]\n", "t.yaml:9:9: analysis.band: ",
          "the band must run from low to high, got 100 Hz to 10 Hz");
    FAILS(BEAM "analysis:\n  band: [0 Hz, 10 Hz]\n", "t.yaml:9:10: analysis.band[0]: ",
          "must be positive");
    FAILS(BEAM "analysis:\n  band: [1 Hz, 2 mm]\n", "t.yaml:9:16: analysis.band[1]: ",
          "unit 'mm' is a length, expected a frequency");
    FAILS(BEAM "analysis:\n  band: 100 Hz\n", "t.yaml:9:9: analysis.band: ",
          "expected two frequencies [low, high]");
    FAILS(BEAM "analysis:\n  peaks: middle\n", "t.yaml:9:10: analysis.peaks: ",
          "unknown peak definition 'middle'; expected lobe or energy");
    FAILS(BEAM "analysis:\n  peak_energy: 1.5\n", "t.yaml:9:16: analysis.peak_energy: ",
          "must not exceed 1");
    FAILS(BEAM "analysis:\n  peak_energy: 0\n", "t.yaml:9:16: analysis.peak_energy: ",
          "must be positive");
}

static void test_design_values(void)
{
    FAILS(BEAM "design:\n  targets: [1, 1]\n", "t.yaml:9:16: design.targets[1]: ",
          "mode 1 is listed twice");
    FAILS(BEAM "design:\n  targets: [0]\n", "t.yaml:9:13: design.targets[0]: ",
          "a target mode number must lie between 1 and 32, got 0");
    FAILS(BEAM "design:\n  targets: [2, 33]\n", "t.yaml:9:16: design.targets[1]: ",
          "between 1 and 32");
    FAILS(BEAM "design:\n  targets: []\n", "t.yaml:9:12: design.targets: ",
          "expected a list of mode numbers");
    FAILS(BEAM "design:\n  budget: lots\n", "t.yaml:9:11: design.budget: ",
          "expected 'transducer' or a mass such as '8 g'");
    FAILS(BEAM "design:\n  budget: -8 g\n", "t.yaml:9:11: design.budget: ", "must be positive");
    FAILS(BEAM "design:\n  amplitude: {x: 1 mm}\n", "t.yaml:9:18: design.amplitude.x: ",
          "'x' is not a mode number");
    FAILS(BEAM "design:\n  amplitude: {1: -1 mm}\n", "t.yaml:9:18: design.amplitude.1: ",
          "must be positive, got '-1 mm'");
    FAILS(BEAM "design:\n  amplitude: [1 mm]\n", "t.yaml:9:14: design.amplitude: ",
          "expected a mapping of mode number to tip amplitude");
    FAILS(BEAM "design:\n  rulebook: [a]\n", "t.yaml:9:13: design.rulebook: ",
          "expected a string");

    hda_config *cfg = load(BEAM "design:\n  targets: 2\n  budget: transducer\n");
    CU_ASSERT_EQUAL(cfg->design.ntarget, 1);
    CU_ASSERT_EQUAL(cfg->design.target[0], 2);
    CU_ASSERT_EQUAL(cfg->design.budget_transducer, 1);
    hda_config_free(cfg);
}

/* A master-curve entry under materials: (line 8 on) with the given tables. */
#define MASTER(freq, storage, loss, shift)                                               \
    BEAM "materials:\n"                                                                  \
         "  m:\n"                                                                        \
         "    model: master-curve\n"                                                     \
         "    density: 1000\n"                                                           \
         "    frequency: " freq "\n"                                                     \
         "    storage_modulus: " storage "\n"                                            \
         "    loss_modulus: " loss "\n"                                                  \
         "    " shift "\n"

static void test_material_errors(void)
{
    FAILS(BEAM "materials:\n  m: {model: maxwell, density: 1000}\n",
          "t.yaml:9:14: materials.m.model: ",
          "unknown model 'maxwell'; known models: constant, master-curve, fractional-zener");
    FAILS(MASTER("[1 Hz, 10 Hz, 5 Hz]", "[1 MPa, 2 MPa, 3 MPa]", "[1 MPa, 2 MPa, 3 MPa]",
                 "wlf: {c1: 8, c2: 100, t_ref: 20 degC}"),
          "t.yaml:12:30: materials.m.frequency[2]: ",
          "master curve frequency must increase: 5 Hz follows 10 Hz");
    FAILS(MASTER("[1 Hz, 1 Hz]", "[1 MPa, 2 MPa]", "[1 MPa, 2 MPa]",
                 "wlf: {c1: 8, c2: 100, t_ref: 20 degC}"),
          "t.yaml:12:23: materials.m.frequency[1]: ", "master curve frequency must increase");
    FAILS(MASTER("[1 Hz, 10 Hz, 100 Hz]", "[1 MPa, 2 MPa]", "[1 MPa, 2 MPa, 3 MPa]",
                 "wlf: {c1: 8, c2: 100, t_ref: 20 degC}"),
          "t.yaml:13:22: materials.m.storage_modulus: ", "has 2 values but frequency has 3");
    FAILS(MASTER("[1 Hz]", "[1 MPa]", "[1 MPa]", "wlf: {c1: 8, c2: 100, t_ref: 20 degC}"),
          "t.yaml:12:16: materials.m.frequency: ", "at least 2 values");
    FAILS(MASTER("[1 Hz, 10 Hz]", "[1 MPa, -2 MPa]", "[1 MPa, 2 MPa]",
                 "wlf: {c1: 8, c2: 100, t_ref: 20 degC}"),
          "t.yaml:13:30: materials.m.storage_modulus[1]: ", "must be positive");
    FAILS(MASTER("[1 Hz, 10 Hz]", "[1 MPa, 2 MPa]", "[1 MPa, 2 MPa]",
                 "shift: {temperature: [10 degC, 0 degC], a_T: [1, 2]}"),
          "t.yaml:15:36: materials.m.shift.temperature[1]: ", "shift temperatures must increase");
    FAILS(MASTER("[1 Hz, 10 Hz]", "[1 MPa, 2 MPa]", "[1 MPa, 2 MPa]",
                 "shift: {temperature: [0 degC, 10 degC], a_T: [1, 0]}"),
          "t.yaml:15:54: materials.m.shift.a_T[1]: ", "must be positive");
    FAILS(MASTER("[1 Hz, 10 Hz]", "[1 MPa, 2 MPa]", "[1 MPa, 2 MPa]",
                 "shift: {temperature: [0 degC, 10 degC, 20 degC], a_T: [1, 2]}"),
          "t.yaml:15:59: materials.m.shift.a_T: ", "has 2 values but temperature has 3");
    FAILS(MASTER("[1 Hz, 10 Hz]", "[1 MPa, 2 MPa]", "[1 MPa, 2 MPa]", "source: none"),
          "t.yaml:10:5: materials.m: ", "a master curve needs 'shift:'");
    FAILS(MASTER("[1 Hz, 10 Hz]", "[1 MPa, 2 MPa]", "[1 MPa, 2 MPa]",
                 "wlf: {c1: 8, c2: 100, t_ref: 20}"),
          "t.yaml:15:34: materials.m.wlf.t_ref: ", "write e.g. \"20 degC\"");
    FAILS(BEAM "materials:\n  m: {youngs_modulus: 1 GPa, density: 1000, loss_factor: -0.1}\n",
          "t.yaml:9:58: materials.m.loss_factor: ", "must not be negative, got '-0.1'");
    FAILS(BEAM "materials:\n  m: {model: constant, shear_modulus: 1 MPa, loss_factor: -1, "
               "density: 1000}\n",
          "t.yaml:9:59: materials.m.loss_factor: ", "must not be negative");
    FAILS(BEAM "materials:\n  m: {youngs_modulus: 1 GPa, density: 0}\n",
          "t.yaml:9:39: materials.m.density: ", "must be positive");
    FAILS(BEAM "materials:\n  m: {youngs_modulus: 1 GPa, density: 1, poisson: 0.5}\n",
          "t.yaml:9:51: materials.m.poisson: ", "between -1 and 0.5");
    FAILS(BEAM "materials:\n  z: {model: fractional-zener, density: 1000, g0: 1 MPa, "
               "g_inf: 1 GPa, alpha: 1.2, tau: 1 us}\n",
          "t.yaml:9:79: materials.z.alpha: ", "strictly between 0 and 1, got 1.2");
    FAILS(BEAM "materials:\n  z: {model: fractional-zener, density: 1000, g0: 1 MPa, "
               "g_inf: 0.5 MPa, alpha: 0.5, tau: 1 us}\n",
          "t.yaml:9:65: materials.z.g_inf: ", "must exceed g0");
}

/* A data directory holding the given library files, for tests of the shipped
 * library's own checks; the caller removes it with rm_datadir(). */
static void make_datadir(char *dir, const char *materials, const char *transducers)
{
    strcpy(dir, "/tmp/hda-test-data-XXXXXX");
    CU_ASSERT_PTR_NOT_NULL_FATAL(mkdtemp(dir));
    const char *text[2] = {materials, transducers};
    const char *name[2] = {"materials.yaml", "transducers.yaml"};
    for (int i = 0; i < 2; i++) {
        char path[256];
        snprintf(path, sizeof path, "%s/%s", dir, name[i]);
        FILE *f = fopen(path, "w");
        CU_ASSERT_PTR_NOT_NULL_FATAL(f);
        fputs(text[i], f);
        fclose(f);
    }
}

static void rm_datadir(const char *dir)
{
    char path[256];
    snprintf(path, sizeof path, "%s/materials.yaml", dir);
    unlink(path);
    snprintf(path, sizeof path, "%s/transducers.yaml", dir);
    unlink(path);
    rmdir(dir);
}

static void test_shipped_entries_need_source(void)
{
    static const char tr_ok[] = "hda: 1\ntransducers:\n  T: {source: datasheet}\n";
    static const char mat_ok[] = "hda: 1\nmaterials:\n"
                                 "  Al: {youngs_modulus: 70 GPa, density: 2700, source: x}\n";
    char dir[64], want[160];
    hda_config *cfg = NULL;

    make_datadir(dir, "hda: 1\nmaterials:\n  Al: {youngs_modulus: 70 GPa, density: 2700}\n",
                 tr_ok);
    CU_ASSERT_EQUAL(hda_config_load_string(BEAM, "t.yaml", dir, &cfg), HDA_EINPUT);
    snprintf(want, sizeof want, "%s/materials.yaml:3:7: materials.Al: missing required key "
             "'source'", dir);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), want);
    rm_datadir(dir);

    make_datadir(dir, mat_ok, "hda: 1\ntransducers:\n  T: {length: 1 mm}\n");
    CU_ASSERT_EQUAL(hda_config_load_string(BEAM, "t.yaml", dir, &cfg), HDA_EINPUT);
    snprintf(want, sizeof want, "%s/transducers.yaml:3:6: transducers.T: missing required "
             "key 'source'", dir);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), want);
    rm_datadir(dir);

    make_datadir(dir, "hda: 2\nmaterials: {}\n", tr_ok);
    CU_ASSERT_EQUAL(hda_config_load_string(BEAM, "t.yaml", dir, &cfg), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "unsupported library version 2"));
    rm_datadir(dir);

    make_datadir(dir, "hda: 1\n", tr_ok);
    CU_ASSERT_EQUAL(hda_config_load_string(BEAM, "t.yaml", dir, &cfg), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "missing required key 'materials'"));
    rm_datadir(dir);

    /* A config's own transducers may omit the source. */
    make_datadir(dir, mat_ok, tr_ok);
    const char beam_al[] = "hda: 1\ntransducers: {U: {length: 1 mm}}\n"
                           "beam: {length: 1, width: 0.1, thickness: 0.01, material: Al, "
                           "boundary: free-free}\n";
    CU_ASSERT_EQUAL(hda_config_load_string(beam_al, "t.yaml", dir, &cfg), HDA_OK);
    CU_ASSERT_STRING_EQUAL(hda_library_transducer_names(cfg->lib), "T, U");
    CU_ASSERT_STRING_EQUAL(hda_library_material_names(cfg->lib), "Al");
    CU_ASSERT_STRING_EQUAL(cfg->beam.material->source, "x");
    hda_config_free(cfg);
    rm_datadir(dir);
}

/* Every shipped entry loads, names its source and is of the expected kind. */
static void test_shipped_library(void)
{
    static const struct {
        const char *name;
        hda_ve_model model;
    } want[] = {
        {"Al-6082", HDA_VE_NONE},          {"Al-6061", HDA_VE_NONE},
        {"steel", HDA_VE_NONE},            {"3M-2552-foil", HDA_VE_NONE},
        {"ISD112-master", HDA_VE_MASTER},  {"ISD112-zener", HDA_VE_ZENER},
        {"ISD113", HDA_VE_CONSTANT},       {"ISD112", HDA_VE_CONSTANT},
        {"C-1002-01", HDA_VE_CONSTANT},    {"C-1002-03", HDA_VE_CONSTANT},
        {"3M-2552-core", HDA_VE_CONSTANT},
    };
    hda_config *cfg = load(BEAM);
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        const hda_material *m = hda_library_material(cfg->lib, want[i].name);
        CU_ASSERT_PTR_NOT_NULL_FATAL(m);
        CU_ASSERT_EQUAL(m->model, want[i].model);
        CU_ASSERT(strlen(m->source) > 40);
        CU_ASSERT(strlen(m->source) < sizeof m->source - 1); /* not truncated */
        CU_ASSERT(m->density > 900 && m->density < 8000);
        CU_ASSERT(m->youngs_modulus > 0);
    }
    static const char *const tr[] = {"P-876.A12", "PIC255-plate", "PZT-5A-plate"};
    for (int i = 0; i < 3; i++) {
        hda_node t = hda_library_transducer(cfg->lib, tr[i]);
        CU_ASSERT_EQUAL(hda_node_kind_of(t), HDA_NODE_MAP);
        double d31 = 0, c = 0;
        hda_node cer = hda_node_get(t, "ceramic");
        CU_ASSERT_EQUAL(hda_cfg_number(cer, "d31", HDA_DIM_CHARGE_PER_FORCE, HDA_REQUIRED, &d31),
                        HDA_OK);
        CU_ASSERT(d31 < -170e-12 && d31 > -181e-12);
        CU_ASSERT_EQUAL(hda_cfg_number(t, "capacitance", HDA_DIM_CAPACITANCE,
                                       HDA_REQUIRED | HDA_POSITIVE, &c), HDA_OK);
        CU_ASSERT(c > 80e-9 && c < 130e-9);
    }
    double c = 0, s11 = 0, g31 = 0;
    hda_node p876 = hda_library_transducer(cfg->lib, "P-876.A12");
    CU_ASSERT_EQUAL(hda_cfg_number(p876, "capacitance", HDA_DIM_CAPACITANCE, 0, &c), HDA_OK);
    UNIT_REL(c, 90e-9, 1e-14);
    hda_node cer = hda_node_get(p876, "ceramic");
    CU_ASSERT_EQUAL(hda_cfg_number(cer, "s11", HDA_DIM_COMPLIANCE, 0, &s11), HDA_OK);
    UNIT_REL(s11, 16.1e-12, 1e-14);
    CU_ASSERT_EQUAL(hda_cfg_number(cer, "g31", HDA_DIM_FIELD_PER_STRESS, 0, &g31), HDA_OK);
    UNIT_REL(g31, -11.3e-3, 1e-14);
    hda_config_free(cfg);
}

/* ---- Located nodes --------------------------------------------------------- */

static void test_nodes(void)
{
    hda_doc *doc = NULL;
    const char text[] = "a:\n"
                        "  list: [1 mm, 2 mm, 3 mm]\n"
                        "  block:\n"
                        "    - 4 Hz\n"
                        "    - 5 Hz\n"
                        "  one: 7 V\n"
                        "  flag: yes\n"
                        "  bad: maybe\n"
                        "patches:\n"
                        "  - {core: {thickness: 1 mm}}\n"
                        "  - core:\n"
                        "      thickness: 0.254 mm\n";
    CU_ASSERT_EQUAL_FATAL(hda_doc_load_string(text, "n.yaml", &doc), HDA_OK);
    CU_ASSERT_STRING_EQUAL(hda_doc_file(doc), "n.yaml");
    hda_node root = hda_doc_root(doc);
    CU_ASSERT_EQUAL(hda_node_kind_of(root), HDA_NODE_MAP);
    CU_ASSERT_EQUAL(hda_node_len(root), 2);
    hda_node a = hda_node_get(root, "a");
    double v[4] = {0};
    int n = -1;
    CU_ASSERT_EQUAL(hda_cfg_numbers(a, "list", HDA_DIM_LENGTH, HDA_POSITIVE, v, 4, &n), HDA_OK);
    CU_ASSERT_EQUAL(n, 3);
    UNIT_REL(v[2], 3e-3, 1e-14);
    CU_ASSERT_EQUAL(hda_cfg_numbers(a, "block", HDA_DIM_FREQUENCY, 0, v, 4, &n), HDA_OK);
    CU_ASSERT_EQUAL(n, 2);
    UNIT_REL(v[1], 5, 1e-14);
    CU_ASSERT_EQUAL(hda_cfg_numbers(a, "one", HDA_DIM_VOLTAGE, 0, v, 4, &n), HDA_OK);
    CU_ASSERT_EQUAL(n, 1);
    UNIT_REL(v[0], 7, 1e-14);
    CU_ASSERT_EQUAL(hda_cfg_numbers(a, "absent", HDA_DIM_VOLTAGE, 0, v, 4, &n), HDA_OK);
    CU_ASSERT_EQUAL(n, 0);
    CU_ASSERT_EQUAL(hda_cfg_numbers(a, "list", HDA_DIM_LENGTH, 0, v, 2, &n), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "n.yaml:2:9: a.list: takes at most 2 values, got 3");
    CU_ASSERT_EQUAL(hda_cfg_numbers(a, "block", HDA_DIM_LENGTH, 0, v, 4, &n), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(),
                           "n.yaml:4:7: a.block[0]: unit 'Hz' is a frequency, expected a length");
    CU_ASSERT_EQUAL(hda_cfg_numbers(a, "absent", HDA_DIM_VOLTAGE, HDA_REQUIRED, v, 4, &n),
                    HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "n.yaml:2:3: a: missing required key 'absent'");

    int flag = 0;
    CU_ASSERT_EQUAL(hda_cfg_bool(a, "flag", 0, &flag), HDA_OK);
    CU_ASSERT_EQUAL(flag, 1);
    CU_ASSERT_EQUAL(hda_cfg_bool(a, "bad", 0, &flag), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "n.yaml:8:8: a.bad: expected true or false, got 'maybe'");
    long i = 5;
    CU_ASSERT_EQUAL(hda_cfg_int(a, "absent", 0, &i), HDA_OK);
    CU_ASSERT_EQUAL(i, 5);
    CU_ASSERT_EQUAL(hda_cfg_int(a, "one", 0, &i), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "n.yaml:6:8: a.one: expected a whole number, got '7 V'");
    const char *s = "unchanged";
    CU_ASSERT_EQUAL(hda_cfg_string(a, "absent", 0, &s), HDA_OK);
    CU_ASSERT_STRING_EQUAL(s, "unchanged");
    CU_ASSERT_EQUAL(hda_cfg_string(a, "one", 0, &s), HDA_OK);
    CU_ASSERT_STRING_EQUAL(s, "7 V");
    CU_ASSERT_EQUAL(hda_cfg_string(a, "list", 0, &s), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "n.yaml:2:9: a.list: expected a string, got a sequence");
    double x = 0;
    CU_ASSERT_EQUAL(hda_cfg_number(hda_node_get(a, "one"), "k", HDA_DIM_NONE, 0, &x),
                    HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "n.yaml:6:8: a.one: expected a mapping, got '7 V'");

    /* Paths, positions and keys. */
    hda_node ps = hda_node_get(root, "patches");
    hda_node t1 = hda_node_get(hda_node_get(hda_node_at(ps, 1), "core"), "thickness");
    CU_ASSERT_STRING_EQUAL(t1.path, "patches[1].core.thickness");
    CU_ASSERT_EQUAL(hda_node_line(t1), 12);
    CU_ASSERT_EQUAL(hda_node_column(t1), 18);
    CU_ASSERT_STRING_EQUAL(hda_node_scalar(t1), "0.254 mm");
    hda_node val;
    CU_ASSERT_STRING_EQUAL(hda_node_key_at(a, 2, &val), "one");
    CU_ASSERT_STRING_EQUAL(val.path, "a.one");
    CU_ASSERT_PTR_NULL(hda_node_key_at(a, 99, &val));
    CU_ASSERT(!hda_node_present(val));
    CU_ASSERT_PTR_NULL(hda_node_scalar(a));
    CU_ASSERT_EQUAL(hda_node_len(t1), 0);

    /* An absent node is placed at its nearest present ancestor. */
    hda_node gone = hda_node_get(hda_node_at(ps, 1), "constraining");
    CU_ASSERT(!hda_node_present(gone));
    CU_ASSERT_EQUAL(hda_node_kind_of(gone), HDA_NODE_NONE);
    CU_ASSERT_EQUAL(hda_node_line(gone), 0);
    CU_ASSERT_EQUAL(hda_node_error(gone, "missing layer %d", 2), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "n.yaml:11:5: patches[1].constraining: missing layer 2");
    hda_node far = hda_node_at(ps, 7);
    CU_ASSERT_STRING_EQUAL(far.path, "patches[7]");
    hda_node_error(far, "x");
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "n.yaml:10:3: patches[7]: x");
    hda_node_error(root, "top");
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "n.yaml:1:1: top");

    static const char *const allowed[] = {"core", NULL};
    CU_ASSERT_EQUAL(hda_node_check_keys(hda_node_at(ps, 0), allowed), HDA_OK);
    CU_ASSERT_EQUAL(hda_node_check_keys(a, allowed), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(),
                           "n.yaml:2:3: a.list: unknown key 'list'; allowed keys: core");
    CU_ASSERT_EQUAL(hda_node_expect_map(ps, "patch settings"), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(),
                           "n.yaml:10:3: patches: expected patch settings, got a sequence");
    hda_doc_free(doc);

    /* An empty document has an absent root; freeing NULL is fine. */
    CU_ASSERT_EQUAL(hda_doc_load_string("", "e.yaml", &doc), HDA_OK);
    CU_ASSERT(!hda_node_present(hda_doc_root(doc)));
    hda_doc_free(doc);
    hda_doc_free(NULL);
    hda_config_free(NULL);
    CU_ASSERT_EQUAL(hda_doc_load("/nonexistent-hda/x.yaml", &doc), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(),
                           "cannot open '/nonexistent-hda/x.yaml': No such file or directory");
}

/* ---- Material evaluation --------------------------------------------------- */

static const double T20 = 293.15;

static void test_master_curve(void)
{
    hda_config *cfg = load(BEAM);
    const hda_material *m = hda_library_material(cfg->lib, "ISD112-master");
    double complex g;
    /* THEORY.md 9: at 20 degC and 100 Hz G' is about 1.0 MPa with eta 0.98. */
    CU_ASSERT_EQUAL(hda_material_modulus(m, 100, T20, &g), HDA_OK);
    UNIT_REL(creal(g), 1.0e6, 0.04);
    UNIT_REL(cimag(g) / creal(g), 0.98, 0.02);
    /* By hand: a_T(20 degC) = 2.45660e4, so f_R = 2.4566e6 Hz lies 0.39034 of
     * the way (in log10) from 1e6 to 1e7 Hz; G' = 6.59947e5 (2.06023e6 /
     * 6.59947e5)^0.39034. */
    double s = log10(2.45660e6) - 6;
    UNIT_REL(creal(g), 6.59947e5 * pow(2.06023e6 / 6.59947e5, s), 1e-12);
    UNIT_REL(cimag(g), 6.57567e5 * pow(1.95406e6 / 6.57567e5, s), 1e-12);

    /* On a table point the curve returns the table's numbers. */
    CU_ASSERT_EQUAL(hda_material_modulus(m, 1e7 / 2.45660e4, T20, &g), HDA_OK);
    UNIT_REL(creal(g), 2.06023e6, 1e-12);
    UNIT_REL(cimag(g), 1.95406e6, 1e-12);
    /* Halfway between 20 and 30 degC ln a_T is the mean of its neighbours. */
    double at25 = sqrt(2.45660e4 * 9.00720e3);
    CU_ASSERT_EQUAL(hda_material_modulus(m, 1e5 / at25, T20 + 5, &g), HDA_OK);
    UNIT_REL(creal(g), 2.10295e5, 1e-12);
    UNIT_REL(cimag(g), 1.79910e5, 1e-12);
    /* Warmer is softer. */
    double complex cold, hot;
    CU_ASSERT_EQUAL(hda_material_modulus(m, 100, T20, &g), HDA_OK);
    CU_ASSERT_EQUAL(hda_material_modulus(m, 100, 273.15, &cold), HDA_OK);
    CU_ASSERT_EQUAL(hda_material_modulus(m, 100, 323.15, &hot), HDA_OK);
    CU_ASSERT(creal(cold) > creal(g) && creal(hot) < creal(g));

    /* Outside the shift table or the master curve: a sentence, not a number. */
    g = 7;
    CU_ASSERT_EQUAL(hda_material_modulus(m, 100, 403.15, &g), HDA_EINPUT);
    CU_ASSERT_EQUAL(creal(g), 7);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "material 'ISD112-master': temperature 130 \u00B0C "
                                         "lies outside its shift table (-10 to 120 \u00B0C)");
    CU_ASSERT_EQUAL(hda_material_modulus(m, 100, 253.15, &g), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "temperature -20 \u00B0C lies outside"));
    CU_ASSERT_EQUAL(hda_material_modulus(m, 1e9, T20, &g), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "material 'ISD112-master': reduced frequency "
                                         "2.457e+13 Hz (1e+09 Hz at 20 \u00B0C) lies outside "
                                         "its master curve (1 to 1e+12 Hz)");
    CU_ASSERT_EQUAL(hda_material_modulus(m, 0, T20, &g), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "must be positive"));
    CU_ASSERT_EQUAL(hda_material_modulus(NULL, 100, T20, &g), HDA_EINPUT);
    hda_config_free(cfg);
}

static void test_wlf(void)
{
    hda_config *cfg = load(MASTER("[1 Hz, 1 MHz]", "[0.1 MPa, 10 MPa]", "[0.1 MPa, 1 MPa]",
                                  "wlf: {c1: 8.86, c2: 101.6, t_ref: 20 degC}"));
    const hda_material *m = hda_library_material(cfg->lib, "m");
    double complex g;
    /* At t_ref a_T = 1 and 1 kHz is the log-midpoint of the table. */
    CU_ASSERT_EQUAL(hda_material_modulus(m, 1e3, T20, &g), HDA_OK);
    UNIT_REL(creal(g), 1e6, 1e-12);
    UNIT_REL(cimag(g), sqrt(1e5 * 1e6), 1e-12);
    /* At 30 degC log10 a_T = -8.86 * 10 / 111.6. */
    double log_at = -8.86 * 10 / 111.6;
    double s = (3 + log_at) / 6;
    CU_ASSERT_EQUAL(hda_material_modulus(m, 1e3, T20 + 10, &g), HDA_OK);
    UNIT_REL(creal(g), 1e5 * pow(100, s), 1e-12);
    UNIT_REL(cimag(g), 1e5 * pow(10, s), 1e-12);
    /* The youngs_modulus of a core defaults to 3 G' at 20 degC and 100 Hz. */
    CU_ASSERT_EQUAL(hda_material_modulus(m, 100, T20, &g), HDA_OK);
    UNIT_REL(m->youngs_modulus, 3 * creal(g), 1e-14);
    /* Below t_ref - c2 the WLF equation has no meaning. */
    CU_ASSERT_EQUAL(hda_material_modulus(m, 1e3, T20 - 101.6, &g), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "material 'm': temperature -81.6 \u00B0C is "
                                                "below the WLF limit"));
    /* Far from t_ref the reduced frequency leaves the table. */
    CU_ASSERT_EQUAL(hda_material_modulus(m, 1e3, T20 + 60, &g), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "lies outside its master curve"));
    hda_config_free(cfg);
}

static void test_zener(void)
{
    hda_config *cfg = load(BEAM);
    const hda_material *m = hda_library_material(cfg->lib, "ISD112-zener");
    const double g0 = 3.504e5, ginf = 3.062e9, alpha = 0.675, tau = 8.230e-9;
    double complex g;
    /* At w tau = 1, (i w tau)^a = e^{i a pi/2} =: z and z/(1+z) = (1 + i tan(a pi/4))/2,
     * so G = (g0 + ginf)/2 + i (ginf - g0) tan(a pi/4)/2. */
    double f1 = 1 / (2 * M_PI * tau);
    CU_ASSERT_EQUAL(hda_material_modulus(m, f1, T20, &g), HDA_OK);
    UNIT_REL(creal(g), (g0 + ginf) / 2, 1e-12);
    UNIT_REL(cimag(g), (ginf - g0) * tan(alpha * M_PI / 4) / 2, 1e-12);
    /* Static: G0; at 100 Hz the fit is close to the master curve at 20 degC. */
    CU_ASSERT_EQUAL(hda_material_modulus(m, 0, T20, &g), HDA_OK);
    UNIT_REL(creal(g), g0, 1e-15);
    CU_ASSERT_EQUAL(cimag(g), 0);
    CU_ASSERT_EQUAL(hda_material_modulus(m, 100, T20, &g), HDA_OK);
    double x = pow(2 * M_PI * 100 * tau, alpha), c = x * cos(alpha * M_PI / 2),
           sn = x * sin(alpha * M_PI / 2);
    /* (g0 + ginf (c + i s)) / (1 + c + i s) with real arithmetic. */
    double nr = g0 + ginf * c, ni = ginf * sn, dr = 1 + c, di = sn, dd = dr * dr + di * di;
    UNIT_REL(creal(g), (nr * dr + ni * di) / dd, 1e-12);
    UNIT_REL(cimag(g), (ni * dr - nr * di) / dd, 1e-12);
    UNIT_REL(cimag(g) / creal(g), 0.96, 0.02);
    CU_ASSERT_EQUAL(hda_material_modulus(m, -1, T20, &g), HDA_EINPUT);
    hda_config_free(cfg);
}

static void test_constant_and_elastic(void)
{
    hda_config *cfg = load(BEAM);
    double complex g;
    const hda_material *m = hda_library_material(cfg->lib, "ISD113");
    CU_ASSERT_EQUAL(hda_material_modulus(m, 123.4, 250, &g), HDA_OK);
    UNIT_REL(creal(g), 0.8e6, 1e-15);
    UNIT_REL(cimag(g), 0.8e6 * 1.1, 1e-15);
    UNIT_REL(m->youngs_modulus, 2.4e6, 1e-15);
    m = hda_library_material(cfg->lib, "ISD112");
    CU_ASSERT_EQUAL(hda_material_modulus(m, 5000, 350, &g), HDA_OK);
    UNIT_REL(creal(g), 3e6, 1e-15);
    UNIT_REL(cimag(g), 3e6 * 0.98, 1e-15);
    m = hda_library_material(cfg->lib, "C-1002-03");
    CU_ASSERT_EQUAL(hda_material_modulus(m, 1, 300, &g), HDA_OK);
    UNIT_REL(creal(g), 20e6, 1e-15);
    m = cfg->beam.material;
    CU_ASSERT_EQUAL(hda_material_modulus(m, 100, T20, &g), HDA_OK);
    UNIT_REL(creal(g), 70e9, 1e-15);
    UNIT_REL(cimag(g), 70e9 * 1e-4, 1e-12);
    UNIT_REL(m->density, 2700, 1e-15);
    hda_config_free(cfg);
}

/* ---- Bounded input, plausible ranges and limits (issue 10) ------------------ */

/* A seeded xorshift generator, so that a failing case can be replayed:
 * HDA_TEST_SEED overrides the seed each property test prints on failure. */
static unsigned long long rng_state;
static void rng_seed(unsigned long long dflt)
{
    const char *e = getenv("HDA_TEST_SEED");
    rng_state = e && *e ? strtoull(e, NULL, 10) : dflt;
    if (!rng_state)
        rng_state = 1;
}
static unsigned long long rng_next(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}
/* Uniform in [0, 1). */
static double rng_unit(void) { return (double)(rng_next() >> 11) / 9007199254740992.0; }

/* One range-checked key of the paper cantilever: its line in BEAM-like
 * text, the YAML around the value, its range, and a unit to write it in. */
typedef struct range_key {
    const char *key;                 /* for messages */
    const char *before, *after;      /* the config around the value */
    int line, column;                /* where the value starts */
    hda_range range;
    const char *unit;                /* written after the number */
    double unit_scale;               /* SI per unit */
    double (*stored)(const hda_config *);
    int slender;                     /* after: a thickness (m) of a hundredth of the value */
} range_key;

static double got_length(const hda_config *c) { return c->beam.length; }
static double got_width(const hda_config *c) { return c->beam.width; }
static double got_temperature(const hda_config *c) { return c->analysis.temperature; }
static double got_band_hi(const hda_config *c) { return c->analysis.band[1]; }
static double got_loss(const hda_config *c) { return c->beam.material->loss_factor; }
static double got_density(const hda_config *c) { return c->beam.material->density; }

/* Property: for values spread log-uniformly over 40 decades either side of
 * each key's range, of both signs and in its unit or plain SI, the config
 * loads exactly when the value lies in the range (to 1e-12), keeps the
 * value to 1e-12, and otherwise fails at the value's line and column with
 * the range in the message. */
static void test_range_property(void)
{
    static const range_key keys[] = {
        {"beam.length", "hda: 1\nbeam:\n  length: ", "\n  width: 40 mm\n  thickness: %.17g\n"
         "  material: Al-6082\n  boundary: clamped-free\n", 3, 11, HDA_RANGE_BEAM_LENGTH, "mm",
         1e-3, got_length, 1},
        {"beam.width", "hda: 1\nbeam:\n  length: 286.8 mm\n  width: ", "\n  thickness: 2 mm\n"
         "  material: Al-6082\n  boundary: clamped-free\n", 4, 10, HDA_RANGE_WIDTH, "um", 1e-6,
         got_width, 0},
        {"analysis.temperature", BEAM "analysis:\n  temperature: ", "\n", 9, 16,
         HDA_RANGE_TEMPERATURE, "K", 1, got_temperature, 0},
        {"analysis.band[1]", BEAM "analysis:\n  band: [0.001 Hz, ", "]\n", 9, 20,
         HDA_RANGE_FREQUENCY, "kHz", 1e3, got_band_hi, 0},
        {"materials.m.loss_factor", "hda: 1\nmaterials:\n  m: {youngs_modulus: 70 GPa, "
         "density: 2700, loss_factor: ", "}\nbeam: {length: 1 m, width: 40 mm, thickness: 2 mm, "
         "material: m, boundary: free-free}\n", 3, 59, HDA_RANGE_LOSS_FACTOR, "", 1, got_loss, 0},
        {"materials.m.density", "hda: 1\nmaterials:\n  m: {youngs_modulus: 70 GPa, density: ",
         "}\nbeam: {length: 1 m, width: 40 mm, thickness: 2 mm, material: m, "
         "boundary: free-free}\n", 3, 40, HDA_RANGE_DENSITY, "g/cm^3", 1e3, got_density, 0},
    };
    const unsigned long long seed = 20261215;
    rng_seed(seed);
    int failures = 0;
    for (size_t k = 0; k < sizeof keys / sizeof *keys; k++) {
        const range_key *rk = &keys[k];
        const hda_range r = rk->range;
        const double lo = r.lo > 0 ? r.lo : r.hi * 1e-6;
        for (int i = 0; i < 150 && failures < 5; i++) {
            /* Mostly around the bounds, where a mistake would hide. */
            const double around = rng_unit() < 0.5 ? lo : r.hi;
            double v = around * pow(10, (rng_unit() - 0.5) * (i < 50 ? 0.2 : 80));
            if (rng_unit() < 0.1)
                v = -v;
            if (!isfinite(v) || v == 0)
                continue;
            const int plain = rk->unit[0] == '\0' || rng_unit() < 0.3;
            /* A plain temperature under 150 K is refused as a forgotten degC. */
            if (plain && r.dim == HDA_DIM_TEMPERATURE && v < 150)
                continue;
            char text[1024], num[64], after[512];
            snprintf(num, sizeof num, "%.17g%s%s", plain ? v : v / rk->unit_scale,
                     plain ? "" : " ", plain ? "" : rk->unit);
            double si;
            if (hda_unit_parse(num, r.dim, &si, NULL, 0) != HDA_OK)
                continue; /* out of double range once scaled: refused as such elsewhere */
            /* A beam a hundred times as long as thick stays slender throughout. */
            const double h = fmin(fmax(fabs(si) / 100, 1e-6), 1.0);
            if (rk->slender)
                snprintf(after, sizeof after, rk->after, h);
            else
                snprintf(after, sizeof after, "%s", rk->after);
            snprintf(text, sizeof text, "%s%s%s", rk->before, num, after);
            const int want_ok = si >= r.lo * (1 - 1e-12) && si <= r.hi * (1 + 1e-12) && si > 0;
            hda_config *cfg = NULL;
            const int rc = hda_config_load_string(text, "t.yaml", unit_datadir(), &cfg);
            char where[64];
            snprintf(where, sizeof where, "t.yaml:%d:%d: %s: ", rk->line, rk->column, rk->key);
            int good;
            if (want_ok)
                good = rc == HDA_OK && fabs(rk->stored(cfg) - si) <= 1e-12 * fabs(si);
            else
                good = rc == HDA_EINPUT && !strncmp(hda_errmsg(), where, strlen(where)) &&
                       (strstr(hda_errmsg(), "expected a") || strstr(hda_errmsg(), "expected an") ||
                        strstr(hda_errmsg(), "must be positive") ||
                        strstr(hda_errmsg(), "must not be negative"));
            if (!good) {
                fprintf(stderr, "  seed %llu (HDA_TEST_SEED), %s = '%s' (%.17g SI): status %d, "
                        "want %s; message \"%s\"\n", seed, rk->key, num, si, rc,
                        want_ok ? "accepted" : "refused at the value", hda_errmsg());
                failures++;
            }
            hda_config_free(cfg);
        }
    }
    CU_ASSERT_EQUAL(failures, 0);
}

/* Checks the exact message of hda_unit_parse_in for text in r. */
static void range_says(const char *text, hda_range r, unsigned flags, const char *want,
                       int line)
{
    double v = -1;
    char why[400] = "";
    int rc = hda_unit_parse_in(text, r, flags, &v, why, sizeof why);
    if (rc != HDA_EINPUT || strcmp(why, want))
        fprintf(stderr, "  test_config.c:%d: '%s': status %d, \"%s\"\n    want \"%s\"\n", line,
                text, rc, why, want);
    CU_ASSERT_EQUAL(rc, HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(why, want);
    CU_ASSERT_EQUAL(v, -1);
}
#define RANGE_SAYS(text, r, flags, want) range_says((text), (r), (flags), (want), __LINE__)

static void test_range_messages(void)
{
    RANGE_SAYS("600", HDA_RANGE_BEAM_LENGTH, 0,
               "expected a beam length from 1 mm to 100 m, got '600', which is 600 m (a plain "
               "number is SI); did you mean '600 mm'?");
    RANGE_SAYS("207", HDA_RANGE_YOUNGS_MODULUS, 0,
               "expected a Young's modulus from 1 MPa to 10000 GPa, got '207', which is 207 Pa "
               "(a plain number is SI); did you mean '207 MPa' or '207 GPa'?");
    /* No hint that would land on a bound: 1e9 mg is the 1000 kg top. */
    RANGE_SAYS("1e9", HDA_RANGE_MASS, 0,
               "expected a mass from 1 mg to 1000 kg, got '1e9', which is 1e+09 kg (a plain "
               "number is SI)");
    RANGE_SAYS("1e300", HDA_RANGE_TEMPERATURE, 0,
               "expected a temperature from -200 degC to 500 degC, got '1e300', which is "
               "1e+300 K (a plain temperature is in kelvin)");
    RANGE_SAYS("600 degC", HDA_RANGE_TEMPERATURE, 0,
               "expected a temperature from -200 degC to 500 degC, got '600 degC'");
    RANGE_SAYS("11", HDA_RANGE_LOSS_FACTOR, 0, "expected a loss factor from 0 to 10, got '11'");
    RANGE_SAYS("0 pC/N", HDA_RANGE_D31, HDA_MAGNITUDE,
               "expected a d31 of magnitude from 0.1 pC/N to 10000 pC/N, got '0 pC/N'");
    RANGE_SAYS("-1e-7 C/N", HDA_RANGE_D31, HDA_MAGNITUDE,
               "expected a d31 of magnitude from 0.1 pC/N to 10000 pC/N, got '-1e-7 C/N'");
    /* Without HDA_MAGNITUDE a negative d31 is simply outside. */
    RANGE_SAYS("-180 pC/N", HDA_RANGE_D31, 0,
               "expected a d31 from 0.1 pC/N to 10000 pC/N, got '-180 pC/N'");
    /* A unit error comes before any range. */
    RANGE_SAYS("600 Hz", HDA_RANGE_BEAM_LENGTH, 0, "unit 'Hz' is a frequency, expected a length");

    /* Bounds written in other units are inside despite rounding. */
    const struct {
        const char *text;
        hda_range r;
        unsigned flags;
    } inside[] = {
        {"1 mm", HDA_RANGE_BEAM_LENGTH, 0},  {"100 m", HDA_RANGE_BEAM_LENGTH, 0},
        {"10 um", HDA_RANGE_WIDTH, 0},       {"1 um", HDA_RANGE_THICKNESS, 0},
        {"-200 degC", HDA_RANGE_TEMPERATURE, 0}, {"500 degC", HDA_RANGE_TEMPERATURE, 0},
        {"1 pF", HDA_RANGE_CAPACITANCE, 0},  {"1000 uF", HDA_RANGE_CAPACITANCE, 0},
        {"10 MHz", HDA_RANGE_FREQUENCY, 0},  {"0.001", HDA_RANGE_FREQUENCY, 0},
        {"-180 pC/N", HDA_RANGE_D31, HDA_MAGNITUDE}, {"0", HDA_RANGE_LOSS_FACTOR, 0},
        {"0 mm", HDA_RANGE_GLUE, 0},         {"1 mg", HDA_RANGE_MASS, 0},
    };
    for (size_t i = 0; i < sizeof inside / sizeof *inside; i++) {
        double v;
        char why[400] = "";
        int rc = hda_unit_parse_in(inside[i].text, inside[i].r, inside[i].flags, &v, why,
                                   sizeof why);
        if (rc)
            fprintf(stderr, "  '%s' refused: %s\n", inside[i].text, why);
        CU_ASSERT_EQUAL(rc, HDA_OK);
    }

    char buf[64];
    CU_ASSERT_STRING_EQUAL(hda_unit_format(1e-3, HDA_DIM_LENGTH, buf, sizeof buf), "1 mm");
    CU_ASSERT_STRING_EQUAL(hda_unit_format(0.2868, HDA_DIM_LENGTH, buf, sizeof buf), "286.8 mm");
    CU_ASSERT_STRING_EQUAL(hda_unit_format(1e13, HDA_DIM_PRESSURE, buf, sizeof buf), "10000 GPa");
    CU_ASSERT_STRING_EQUAL(hda_unit_format(1e-15, HDA_DIM_FREQUENCY, buf, sizeof buf), "1e-15 Hz");
    CU_ASSERT_STRING_EQUAL(hda_unit_format(1e15, HDA_DIM_FREQUENCY, buf, sizeof buf), "1e+15 Hz");
    CU_ASSERT_STRING_EQUAL(hda_unit_format(273.15, HDA_DIM_TEMPERATURE, buf, sizeof buf),
                           "0 degC");
    CU_ASSERT_STRING_EQUAL(hda_unit_format(0, HDA_DIM_LENGTH, buf, sizeof buf), "0 m");
    CU_ASSERT_STRING_EQUAL(hda_unit_format(9e-8, HDA_DIM_CAPACITANCE, buf, sizeof buf), "90 nF");
    CU_ASSERT_STRING_EQUAL(hda_unit_format(1e4, HDA_DIM_NONE, buf, sizeof buf), "10000");

    /* The located forms, through a config. */
    FAILS(BEAM_WITH("600", "40 mm", "2 mm", "Al-6082", "clamped-free"),
          "t.yaml:3:11: beam.length: ", "did you mean '600 mm'?");
    FAILS(BEAM_WITH("286.8 mm", "40 mm", "1 m", "Al-6082", "clamped-free"),
          "t.yaml:5:14: beam.thickness: ", "the beam's length is 0.2868 times its thickness; "
          "hda models slender beams, from 5 to 100000 times");
    FAILS(BEAM_WITH("20 m", "40 mm", "0.1 mm", "Al-6082", "clamped-free"),
          "t.yaml:5:14: beam.thickness: ", "the beam's length is 2e+05 times its thickness");
    hda_config_free(load(BEAM_WITH("10 mm", "40 mm", "2 mm", "Al-6082", "clamped-free")));
    hda_config_free(load(BEAM_WITH("10 m", "40 mm", "0.1 mm", "Al-6082", "clamped-free")));
}

/* A config with n patches of a method the core does not know (the core
 * reads only method and span). */
static char *with_patches(int n)
{
    const size_t len = sizeof BEAM + 64 * (size_t)n + 32;
    char *t = malloc(len);
    CU_ASSERT_PTR_NOT_NULL_FATAL(t);
    size_t used = (size_t)snprintf(t, len, "%spatches:\n", BEAM);
    for (int i = 0; i < n; i++)
        used += (size_t)snprintf(t + used, len - used, "  - {method: x, span: [0.1, 0.2]}\n");
    return t;
}

static void test_count_limits(void)
{
    /* No cap on patches: 300, past the 64 of ABI 1, all read. */
    char *t = with_patches(300);
    hda_config *cfg = load(t);
    CU_ASSERT_EQUAL(cfg->npatch, 300);
    hda_config_free(cfg);
    free(t);

    hda_config_free(load(BEAM "analysis: {modes: 20}\nmesh: {elements: 1000}\n"));
    FAILS(BEAM "analysis: {modes: 21}\n", "t.yaml:8:19: analysis.modes: ",
          "the number of modes must lie between 1 and 20, got 21 (more would take");
    FAILS(BEAM "mesh: {elements: 1001}\n", "t.yaml:8:18: mesh.elements: ",
          "the number of elements must lie between 1 and 1000, got 1001 (beyond that");
    FAILS(BEAM "mesh: {elements: 0}\n", "t.yaml:8:18: mesh.elements: ",
          "must lie between 1 and 1000, got 0");
    /* The default targets: every analysed mode, up to the eight design takes. */
    cfg = load(BEAM "analysis: {modes: 12}\n");
    CU_ASSERT_EQUAL(cfg->design.ntarget, HDA_MAX_DESIGN_TARGETS);
    hda_config_free(cfg);
    hda_config_free(load(BEAM "design: {targets: [1, 2, 3, 4, 5, 6, 7, 8]}\n"));
    FAILS(BEAM "design: {targets: [1, 2, 3, 4, 5, 6, 7, 8, 9]}\n", "t.yaml:8:19: design.targets: ",
          "at most 8 target modes, got 9");

    /* 256 materials of a config's own are fine, 257 are not. */
    for (int n = HDA_MAX_LIBRARY_ENTRIES; n <= HDA_MAX_LIBRARY_ENTRIES + 1; n++) {
        size_t len = 64 * (size_t)n + sizeof BEAM + 32, used;
        char *m = malloc(len);
        CU_ASSERT_PTR_NOT_NULL_FATAL(m);
        used = (size_t)snprintf(m, len, "%smaterials:\n", BEAM);
        for (int i = 0; i < n; i++)
            used += (size_t)snprintf(m + used, len - used,
                                     "  m%03d: {youngs_modulus: 70 GPa, density: 2700}\n", i);
        if (n == HDA_MAX_LIBRARY_ENTRIES)
            hda_config_free(load(m));
        else
            FAILS(m, "t.yaml:9:3: materials: ", "at most 256 material entries, got 257");
        free(m);
    }
}

/* Writes len bytes of text to a new temporary file named into path. */
static void temp_file(char *path, const char *text, size_t len)
{
    strcpy(path, "/tmp/hda-test-input-XXXXXX");
    int fd = mkstemp(path);
    CU_ASSERT_FATAL(fd >= 0);
    CU_ASSERT_EQUAL(write(fd, text, len), (ssize_t)len);
    close(fd);
}

/* Loads a config from standard input fed by a child process that writes
 * len bytes of text, repeated forever when endless; returns the status and
 * leaves standard input as it was. */
static int load_stdin(const char *text, size_t len, int endless, hda_config **cfg)
{
    int fds[2];
    CU_ASSERT_FATAL(pipe(fds) == 0);
    pid_t pid = fork();
    CU_ASSERT_FATAL(pid >= 0);
    if (pid == 0) {
        close(fds[0]);
        do {
            for (size_t off = 0; off < len;) {
                ssize_t w = write(fds[1], text + off, len - off);
                if (w <= 0)
                    _exit(0); /* the reader stopped */
                off += (size_t)w;
            }
        } while (endless);
        _exit(0);
    }
    close(fds[1]);
    int saved = dup(STDIN_FILENO);
    dup2(fds[0], STDIN_FILENO);
    close(fds[0]);
    int rc = hda_config_load("-", unit_datadir(), cfg);
    dup2(saved, STDIN_FILENO);
    close(saved);
    kill(pid, SIGTERM);
    waitpid(pid, NULL, 0);
    return rc;
}

static void test_bounded_reading(void)
{
    /* A FIFO without a writer would block forever: the alarm fails the
     * suite instead of hanging it. */
    alarm(20);
    hda_config *cfg = NULL;
    char dir[] = "/tmp/hda-test-dir-XXXXXX";
    CU_ASSERT_PTR_NOT_NULL_FATAL(mkdtemp(dir));
    char fifo[sizeof dir + 16];
    snprintf(fifo, sizeof fifo, "%s/fifo", dir);
    CU_ASSERT_EQUAL_FATAL(mkfifo(fifo, 0600), 0);
    char want[256];

    CU_ASSERT_EQUAL(hda_config_load(dir, unit_datadir(), &cfg), HDA_EINPUT);
    snprintf(want, sizeof want, "cannot read '%s': is a directory, expected a config file", dir);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), want);
    CU_ASSERT_EQUAL(hda_config_load(fifo, unit_datadir(), &cfg), HDA_EINPUT);
    snprintf(want, sizeof want, "cannot read '%s': is a named pipe (FIFO), expected a regular "
             "file (read a pipe as '-', standard input)", fifo);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), want);
    CU_ASSERT_EQUAL(hda_config_load("/dev/zero", unit_datadir(), &cfg), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "cannot read '/dev/zero': is a character device, "
                                         "expected a regular file");
    CU_ASSERT_PTR_NULL(cfg);
    unlink(fifo);
    rmdir(dir);

    /* Exactly the bound loads (a comment pads the beam), one byte more does not. */
    const size_t n = HDA_MAX_INPUT_BYTES;
    char *big = malloc(n + 2);
    CU_ASSERT_PTR_NOT_NULL_FATAL(big);
    memcpy(big, BEAM, sizeof BEAM - 1);
    memset(big + sizeof BEAM - 1, 'x', n - (sizeof BEAM - 1));
    big[sizeof BEAM - 1] = '#';
    big[n - 1] = '\n';
    char path[64];
    temp_file(path, big, n);
    CU_ASSERT_EQUAL(hda_config_load(path, unit_datadir(), &cfg), HDA_OK);
    hda_config_free(cfg);
    cfg = NULL;
    CU_ASSERT_EQUAL(load_stdin(big, n, 0, &cfg), HDA_OK);
    if (cfg)
        CU_ASSERT_STRING_EQUAL(hda_doc_file(cfg->doc), "<stdin>");
    hda_config_free(cfg);
    cfg = NULL;
    unlink(path);
    big[n] = '\n';
    temp_file(path, big, n + 1);
    CU_ASSERT_EQUAL(hda_config_load(path, unit_datadir(), &cfg), HDA_EINPUT);
    snprintf(want, sizeof want, "cannot read '%s': it holds 0.3 MiB, more than the 256 KiB", path);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), want));
    unlink(path);
    /* A pipe is read only up to the bound, however much the writer has. */
    CU_ASSERT_EQUAL(load_stdin(big, n + 1, 0, &cfg), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "cannot read '<stdin>': it holds more than "
                                                "256 KiB"));
    CU_ASSERT_EQUAL(load_stdin("# endless\n", 10, 1, &cfg), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "cannot read '<stdin>': it holds more than"));
    free(big);

    /* A config on standard input is named <stdin> in messages. */
    static const char bad[] = "hda: 1\nbeam: {length: 600}\n";
    CU_ASSERT_EQUAL(load_stdin(bad, sizeof bad - 1, 0, &cfg), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "<stdin>:2:16: beam.length: expected a beam "
                                                "length from 1 mm to 100 m"));
    CU_ASSERT_EQUAL(load_stdin("", 0, 0, &cfg), HDA_EINPUT);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "<stdin>: the config is empty");
    alarm(0);
}

static void test_tags_and_encodings(void)
{
    FAILS("hda: 1\nname: !evil x\n", "t.yaml:2:7: name: ",
          "YAML tag '!evil' is not allowed: a config is plain YAML without tags");
    FAILS("hda: 1\n!k name: x\n", "t.yaml:2:1: name: ", "YAML tag '!k' is not allowed");
    FAILS("hda: 1\nname: [!!binary aGk=]\n", "t.yaml:2:8: name[0]: ",
          "YAML tag '!!binary' is not allowed");
    FAILS("hda: 1\nbeam: !!seq {a: 1}\n", "t.yaml:2:7: beam: ", "YAML tag '!!seq' is not allowed");
    FAILS("hda: 1\nname: !<x:y> z\n", "t.yaml:2:7: name: ", "YAML tag '!<x:y>' is not allowed");
    /* The core schema's own tags say nothing hda does not infer. */
    hda_config_free(load("hda: !!int 1\nname: !!str x\nbeam:\n  length: !!float 0.2868\n"
                         "  width: 40 mm\n  thickness: 2 mm\n  material: Al-6082\n"
                         "  boundary: clamped-free\n"));
    /* A UTF-8 byte-order mark is fine; UTF-16 is refused at 1:1. */
    hda_config_free(load("\xEF\xBB\xBF" BEAM));
    FAILS("\xFF\xFEh\0d\0a\0", "t.yaml:1:1: ", "UTF-16 byte-order mark; hda reads UTF-8 only");
    FAILS("\xFE\xFF\0h\0d", "t.yaml:1:1: ", "UTF-16 byte-order mark");
}

/* Property: in random mappings of up to 3000 keys drawn from a small set,
 * the first duplicate in document order is reported with its own line and
 * its first occurrence's, as a pairwise comparison finds them. */
static void test_duplicate_key_property(void)
{
    const unsigned long long seed = 1000003;
    rng_seed(seed);
    int failures = 0;
    for (int round = 0; round < 25 && failures < 3; round++) {
        const int n = 1 + (int)(rng_next() % 3000);
        const int distinct = n + (int)(rng_next() % (2 * n + 1)); /* often no duplicate */
        int *key = malloc((size_t)n * sizeof *key);
        char *text = malloc(32 * (size_t)n + 64);
        CU_ASSERT_PTR_NOT_NULL_FATAL(key);
        CU_ASSERT_PTR_NOT_NULL_FATAL(text);
        size_t used = (size_t)sprintf(text, "hda: 1\nmaterials:\n");
        for (int i = 0; i < n; i++) {
            key[i] = (int)(rng_next() % (unsigned long long)distinct);
            used += (size_t)sprintf(text + used, "  k%d: 1\n", key[i]);
        }
        int dup = -1, first = -1;
        for (int i = 0; i < n && dup < 0; i++)
            for (int j = 0; j < i && dup < 0; j++)
                if (key[i] == key[j]) {
                    dup = i;
                    first = j;
                }
        hda_config *cfg = NULL;
        int rc = hda_config_load_string(text, "t.yaml", unit_datadir(), &cfg);
        char want[128];
        if (dup >= 0)
            snprintf(want, sizeof want, "t.yaml:%d:3: materials.k%d: duplicate key 'k%d' (first "
                     "given at line %d)", dup + 3, key[dup], key[dup], first + 3);
        else
            snprintf(want, sizeof want, "materials.k%d: expected a material entry", key[0]);
        if (rc != HDA_EINPUT || !strstr(hda_errmsg(), want)) {
            fprintf(stderr, "  seed %llu (HDA_TEST_SEED), round %d, %d keys: \"%s\", want "
                    "\"%s\"\n", seed, round, n, hda_errmsg(), want);
            failures++;
        }
        hda_config_free(cfg);
        free(key);
        free(text);
    }
    CU_ASSERT_EQUAL(failures, 0);
}

static void test_nesting_limit(void)
{
    /* 64 levels (the root mapping and 63 lists) load; 65 do not, refused at
     * the 65th from the event stream before the document is built. */
    char text[512];
    for (int levels = 64; levels <= 65; levels++) {
        int used = snprintf(text, sizeof text, "hda: 1\nx: ");
        for (int i = 1; i < levels; i++)
            text[used++] = '[';
        text[used++] = '1';
        for (int i = 1; i < levels; i++)
            text[used++] = ']';
        text[used++] = '\n';
        text[used] = '\0';
        if (levels == 64)
            FAILS(text, "t.yaml:2:1: x: ", "unknown key 'x'");
        else
            FAILS(text, "t.yaml:2:67: ", "nested more than 64 levels deep");
    }
    /* 100,000 levels took minutes in libyaml's composer; refused at once. */
    const int deep = 100000;
    char *d = malloc(2 * (size_t)deep + 32);
    CU_ASSERT_PTR_NOT_NULL_FATAL(d);
    int used = sprintf(d, "hda: 1\nx: ");
    memset(d + used, '[', (size_t)deep);
    used += deep;
    d[used++] = '1';
    memset(d + used, ']', (size_t)deep);
    used += deep;
    strcpy(d + used, "\n");
    clock_t t0 = clock();
    FAILS(d, "t.yaml:2:67: ", "nested more than 64 levels deep");
    double cpu = (double)(clock() - t0) / CLOCKS_PER_SEC;
    if (!(cpu < 0.5))
        fprintf(stderr, "  100,000 levels took %.3f s of CPU, want < 0.5 s\n", cpu);
    CU_ASSERT(cpu < 0.5);
    free(d);
}

/* A loop gain of zero, for models that only count their loops. */
static int zero_gain(void *data, double omega, double complex *g)
{
    (void)data;
    (void)omega;
    *g = 0;
    return HDA_OK;
}

/* No cap on active loops: 200 of them (past the 64 of ABI 1) are added and
 * a closed-loop solve with all of them gives the open-loop answer, their
 * gain being zero. */
static void test_loop_limit(void)
{
    hda_beam beam = {.length = 0.3, .width = 0.04, .thickness = 0.002, .youngs_modulus = 70e9,
                     .density = 2700, .loss_factor = 1e-4, .bc = {HDA_BC_CLAMPED, HDA_BC_FREE}};
    hda_model *m = NULL;
    CU_ASSERT_EQUAL_FATAL(hda_model_new(&beam, 293.15, &m), HDA_OK);
    CU_ASSERT_EQUAL_FATAL(hda_model_mesh(m, 10), HDA_OK);
    CU_ASSERT_EQUAL_FATAL(hda_model_assemble(m), HDA_OK);
    double *v = calloc((size_t)m->ndof, sizeof *v);
    CU_ASSERT_PTR_NOT_NULL_FATAL(v);
    v[m->ndof - 2] = 1;
    int added = 0;
    while (added < 200 && hda_model_add_loop(m, -1, v, v, zero_gain, NULL) == HDA_OK)
        added++;
    CU_ASSERT_EQUAL(added, 200);
    CU_ASSERT_EQUAL(m->nloop, 200);
    const double f = 50;
    double complex open, closed;
    CU_ASSERT(hda_frf_point(m, 0, 0.3, 0.3, 1, &f, &open) == HDA_OK);
    CU_ASSERT(hda_frf_point(m, 1, 0.3, 0.3, 1, &f, &closed) == HDA_OK);
    UNIT_REL(cabs(closed), cabs(open), 1e-12);
    free(v);
    hda_model_free(m);
}

int main(void)
{
    static const unit_test tests[] = {
        {"full config", test_full_config},
        {"defaults", test_defaults},
        {"spans and boundaries", test_spans_and_boundaries},
        {"support kinds and the default response point", test_support_kinds},
        {"clamp_holds", test_clamp_holds},
        {"points on a support are located errors", test_points_on_supports},
        {"overrides and inline materials", test_overrides_and_inline},
        {"config file", test_config_file},
        {"YAML syntax errors", test_yaml_syntax},
        {"duplicate keys", test_duplicate_keys},
        {"unknown keys", test_unknown_keys},
        {"wrong types", test_wrong_types},
        {"missing keys", test_missing_keys},
        {"non-physical values", test_non_physical},
        {"analysis values", test_analysis_values},
        {"design values", test_design_values},
        {"material entry errors", test_material_errors},
        {"shipped entries need a source", test_shipped_entries_need_source},
        {"shipped library", test_shipped_library},
        {"located nodes", test_nodes},
        {"ISD112 master curve", test_master_curve},
        {"WLF shift", test_wlf},
        {"fractional Zener", test_zener},
        {"constant and elastic", test_constant_and_elastic},
        {"plausible ranges, property", test_range_property},
        {"plausible ranges, messages and formats", test_range_messages},
        {"count limits", test_count_limits},
        {"bounded reading: special files, the size bound, standard input", test_bounded_reading},
        {"tags and encodings", test_tags_and_encodings},
        {"duplicate keys, property", test_duplicate_key_property},
        {"nesting limit", test_nesting_limit},
        {"loop limit", test_loop_limit},
        {NULL, NULL},
    };
    return unit_run("config", tests);
}
