/* hda optimize's parametrisation and text handling, compiled in from
 * rules/optimize.c: the unit box maps to spans inside the beam, in order,
 * without overlap and with lengths in range, and back; an active patch's
 * controller is freed for tuning. */
#include <string.h>
#include "unit.h"
#include "../../rules/optimize.c"

static unsigned long long rng_state;
static double rnd(void) /* xorshift64*, uniform in [0, 1) */
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 0x2545F4914F6CDD1DULL) >> 11) / 9007199254740992.0;
}

/* A combination of n patches with random length ranges that fit the beam. */
static void random_combo(combo *c, int n)
{
    memset(c, 0, sizeof *c);
    c->n = n;
    for (int i = 0; i < n; i++) {
        c->lmax[i] = 0.02 + 0.6 / n * rnd();
        c->lmin[i] = rnd() < 0.3 ? c->lmax[i] : c->lmax[i] * (0.2 + 0.8 * rnd());
    }
}

/* Seeded: every point of the box gives spans in [0, 1], ordered, apart,
 * with lengths in range; point_of() of those spans gives them back. */
static void test_box_to_spans(void)
{
    for (unsigned seed = 1; seed <= 200; seed++) {
        rng_state = 0x9E3779B97F4A7C15ULL * seed;
        const int n = 1 + (int)(rnd() * 5);
        combo c;
        random_combo(&c, n);
        double x[2 * HDA_MAX_TARGETS], span[HDA_MAX_TARGETS][2], back[HDA_MAX_TARGETS][2];
        for (int k = 0; k < 2 * n; k++)
            x[k] = rnd() < 0.1 ? (rnd() < 0.5 ? 0 : 1) : rnd();
        int ok = spans_of(&c, x, span);
        if (!ok)
            fprintf(stderr, "  seed %u: lengths overran the beam\n", seed);
        CU_ASSERT_FATAL(ok);
        for (int i = 0; i < n; i++) {
            const double len = span[i][1] - span[i][0];
            int good = span[i][0] >= 0 && span[i][1] <= 1 + 1e-15 &&
                       len >= c.lmin[i] - 1e-12 && len <= c.lmax[i] + 1e-12 &&
                       (i == 0 || span[i][0] >= span[i - 1][1] - 1e-15);
            if (!good)
                fprintf(stderr, "  seed %u patch %d: span %.6f-%.6f, length range %.6f-%.6f, "
                        "previous end %.6f\n", seed, i, span[i][0], span[i][1], c.lmin[i],
                        c.lmax[i], i ? span[i - 1][1] : 0.0);
            CU_ASSERT(good);
        }
        point_of(&c, (const double(*)[2])span);
        CU_ASSERT_FATAL(spans_of(&c, c.x0, back));
        for (int i = 0; i < n; i++)
            for (int e = 0; e < 2; e++) {
                if (!(fabs(back[i][e] - span[i][e]) < 1e-9))
                    fprintf(stderr, "  seed %u patch %d end %d: %.12f back, want %.12f\n", seed,
                            i, e, back[i][e], span[i][e]);
                CU_ASSERT(fabs(back[i][e] - span[i][e]) < 1e-9);
            }
        /* The searched coordinates: every gap, the lengths that can vary. */
        int want = n;
        for (int i = 0; i < n; i++)
            want += c.lmax[i] > c.lmin[i] + 1e-9;
        CU_ASSERT_EQUAL(c.nvar, want);
    }
}

/* Overlapping wanted spans are pushed apart, in order, inside the beam. */
static void test_point_of_overlaps(void)
{
    combo c;
    memset(&c, 0, sizeof c);
    c.n = 3;
    for (int i = 0; i < 3; i++)
        c.lmin[i] = c.lmax[i] = 0.3;
    const double want[3][2] = {{0.1, 0.4}, {0.2, 0.5}, {0.8, 1.1}};
    double span[3][2];
    point_of(&c, want);
    CU_ASSERT_FATAL(spans_of(&c, c.x0, span));
    UNIT_REL(span[0][0], 0.1, 1e-12);
    UNIT_REL(span[1][0], 0.4, 1e-12); /* pushed behind the first */
    UNIT_REL(span[2][1], 1.0, 1e-12); /* pulled back inside the beam */
    CU_ASSERT(span[1][1] <= span[2][0] + 1e-12);
    /* Lengths that cannot fit the beam together: no spans. */
    double x[6] = {0};
    for (int i = 0; i < 3; i++)
        c.lmin[i] = c.lmax[i] = 0.4;
    CU_ASSERT_FALSE(spans_of(&c, x, span));
}

/* The fixed settings of a controller go and tune: true comes in; every
 * other key, and the lines around, stay. */
static void test_controller_to_tune(void)
{
    char text[512] = "    transducer: P-876.A12\n"
                     "    controller: {law: ppf, mode: 3, cutoff: 384.01 Hz, gain: 5.84, damping: "
                     "0.3, max_shift: 0.2}\n    amplifier: {gain: 1, v_max: 100 V}\n";
    controller_to_tune(text);
    const char *want = "    transducer: P-876.A12\n"
                       "    controller: {law: ppf, mode: 3, max_shift: 0.2, tune: true}\n"
                       "    amplifier: {gain: 1, v_max: 100 V}\n";
    if (strcmp(text, want))
        fprintf(stderr, "  got:\n%s  want:\n%s", text, want);
    CU_ASSERT_STRING_EQUAL(text, want);
    char plain[64] = "    core: {material: ISD112, thickness: 0.254 mm}\n";
    controller_to_tune(plain);
    CU_ASSERT_STRING_EQUAL(plain, "    core: {material: ISD112, thickness: 0.254 mm}\n");
}

/* Brute force: the combinations of the choices allowed under the rule. */
static int brute_count(const optimizer *o)
{
    const int nt = o->d->ntarget;
    int idx[HDA_MAX_TARGETS] = {0}, count = 0;
    for (;;) {
        int ok = 1, above = 0;
        for (int t = 0; t < nt; t++)
            if (o->nchoice[t]) {
                ok &= allowed(o, t, idx[t], above);
                above |= o->choices[t][idx[t]].active;
            }
        count += ok;
        int t = 0;
        while (t < nt && (o->nchoice[t] == 0 || ++idx[t] == o->nchoice[t]))
            idx[t++] = 0;
        if (t == nt)
            return count;
    }
}

/* Seeded: the combinations counted are the brute force's; those made are
 * distinct, allowed, at most cap, ordered by the number of targets changed
 * from the first choice, and all of them when cap allows. */
static void test_combinations(void)
{
    for (unsigned seed = 1; seed <= 120; seed++) {
        rng_state = 0xD1B54A32D192ED03ULL * seed;
        hda_design d;
        hda_optimize_opts opts = hda_optimize_defaults();
        optimizer o;
        memset(&d, 0, sizeof d);
        memset(&o, 0, sizeof o);
        o.d = &d;
        o.opts = &opts;
        opts.ordering_rule = seed % 2;
        d.ntarget = 1 + (int)(rnd() * 5);
        choice store[HDA_MAX_TARGETS][5];
        memset(store, 0, sizeof store);
        for (int t = 0; t < d.ntarget; t++) {
            o.nchoice[t] = (int)(rnd() * 5);
            o.choices[t] = store[t];
            for (int i = 0; i < o.nchoice[t]; i++) {
                store[t][i].active = rnd() < 0.5;
                store[t][i].span[0] = 0.1 * t;
                store[t][i].span[1] = 0.1 * t + 0.05;
                store[t][i].len_min = store[t][i].len_max = 0.05;
            }
        }
        const int want = brute_count(&o), cap = rnd() < 0.5 ? 1000 : 1 + (int)(rnd() * 6);
        combo *list;
        int n, total;
        CU_ASSERT_FATAL(enumerate_combos(&o, cap, &list, &n, &total) == HDA_OK);
        if (total != want || n != (want < cap ? want : cap))
            fprintf(stderr, "  seed %u: counted %d, made %d (cap %d), want %d\n", seed, total, n,
                    cap, want);
        CU_ASSERT_EQUAL(total, want);
        CU_ASSERT_EQUAL(n, want < cap ? want : cap);
        int last_changes = 0;
        for (int a = 0; a < n; a++) {
            int changes = 0, above = 0, ok = 1;
            for (int t = 0; t < d.ntarget; t++) {
                if (!o.nchoice[t]) {
                    ok &= list[a].pick[t] == -1;
                    continue;
                }
                changes += list[a].pick[t] != 0;
                ok &= allowed(&o, t, list[a].pick[t], above);
                above |= o.choices[t][list[a].pick[t]].active;
            }
            for (int b = 0; b < a; b++)
                ok &= memcmp(list[a].pick, list[b].pick, sizeof list[a].pick) != 0;
            if (!ok || changes < last_changes)
                fprintf(stderr, "  seed %u: combination %d bad (changes %d after %d)\n", seed, a,
                        changes, last_changes);
            CU_ASSERT(ok && changes >= last_changes);
            last_changes = changes;
        }
        free(list);
    }
}

int main(void)
{
    static const unit_test tests[] = {
        {"unit box to spans: in the beam, ordered, apart, in range, and back (200 seeds)",
         test_box_to_spans},
        {"overlapping start spans pushed apart inside the beam", test_point_of_overlaps},
        {"an active patch's controller freed for tuning", test_controller_to_tune},
        {"combinations: counted, distinct, allowed, nearest the rule design first (120 seeds)",
         test_combinations},
        {NULL, NULL}};
    return unit_run("optimize", tests);
}
