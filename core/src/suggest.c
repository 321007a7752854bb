/* The "did you mean" of every typo hda answers: the nearest known word by edit distance. */
#include <string.h>
#include "hda/config.h"

/* Optimal string alignment distance (Levenshtein with adjacent
 * transpositions, so that "desing" is one step from "design"), over bytes;
 * words longer than the buffers count as far from everything. */
static int edit_distance(const char *a, const char *b)
{
    enum { MAX = 64 };
    const int na = (int)strlen(a), nb = (int)strlen(b);
    if (na >= MAX || nb >= MAX)
        return MAX;
    int d[MAX + 1][MAX + 1];
    for (int i = 0; i <= na; i++)
        d[i][0] = i;
    for (int j = 0; j <= nb; j++)
        d[0][j] = j;
    for (int i = 1; i <= na; i++)
        for (int j = 1; j <= nb; j++) {
            const int cost = a[i - 1] != b[j - 1];
            int best = d[i - 1][j - 1] + cost;
            if (d[i - 1][j] + 1 < best)
                best = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < best)
                best = d[i][j - 1] + 1;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                d[i - 2][j - 2] + 1 < best)
                best = d[i - 2][j - 2] + 1;
            d[i][j] = best;
        }
    return d[na][nb];
}

const char *hda_suggest(const char *word, const char *const *known, int n)
{
    const char *best = NULL;
    int best_d = 0;
    const int len = (int)strlen(word);
    /* A third of the word's length, at least one: "x" is no typo of "mm". */
    const int limit = len / 3 > 1 ? len / 3 : 1;
    for (int i = 0; i < n; i++) {
        const int d = edit_distance(word, known[i]);
        if (d <= limit && (!best || d < best_d)) {
            best = known[i];
            best_d = d;
        }
    }
    return best;
}
