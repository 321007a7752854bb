/* The one path every number of a report, CSV or JSON document takes: printf
 * that refuses to print a non-finite number and remembers that it did. */
#ifndef HDA_PRINT_H
#define HDA_PRINT_H

#include <stdarg.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* fprintf(out, fmt, ...), except that when any floating-point argument is
 * infinite or NaN nothing at all is written: the call records
 * "internal error: KEY is not finite" (hda_error, HDA_ENUMERIC), latches it
 * for hda_print_refused() and returns HDA_ENUMERIC.  KEY is the JSON key
 * written before that number in fmt ("\"mse\": %.6g" gives mse), else the
 * words before it ("gain margin %.3g" gives gain margin).  Returns HDA_OK
 * otherwise, whether or not the stream's write succeeded (the caller checks
 * ferror() once, when it closes the document).  Positional arguments
 * ("%1$g") are not supported and refused the same way. */
int hda_print(FILE *out, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* hda_print() naming the number KEY in the message (when fmt holds no JSON
 * key, as for the members of an array written one by one). */
int hda_print_named(FILE *out, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* The va_list form of both; key may be NULL. */
int hda_vprint_named(FILE *out, const char *key, const char *fmt, va_list ap);

/* The message of the first number refused since the last hda_print_reset()
 * ("internal error: mse is not finite"), or NULL.  Unlike hda_errmsg() it
 * survives later errors and hda_error_clear(), so the writer of a whole
 * document can check it once before it commits the document.  Per thread. */
const char *hda_print_refused(void);
void hda_print_reset(void);

#ifdef __cplusplus
}
#endif
#endif
