/* report.h - what a report page holds besides its figures' drawing
 * (report.c): the provenance, each run's settings, the SVGs inline */
#ifndef REPORT_H
#define REPORT_H

#include <stdio.h>

#include "interp.h"

/* s (n bytes at most, or to its NUL) as HTML text */
void rp_html_text(FILE *f, const char *s, size_t n);
/* the time a page says it was written, UTC ISO 8601 ("...Z"):
 * SOURCE_DATE_EPOCH when set (1 is returned), else now (0); a bad
 * SOURCE_DATE_EPOCH is a located error at st */
int rp_written(interp *in, const node *st, char when[40]);
/* the provenance block: when, drl's version, the script and its
 * SHA-256, and what each run was */
void rp_provenance(FILE *h, interp *in, const char *when, int from_env,
                   const runres *const *runs, int n);
/* a run's settings: controller, presets, gains, drill, log step, range */
void rp_settings(FILE *h, const runres *r);
/* a figure file inline: an SVG made compact (rp_svg_compact), a PNG as a
 * data URI; 0, or -1 when it is not a regular file or not a figure */
int rp_embed(FILE *f, const char *path);
/* an SVG without what its drawing does not need: the XML prolog,
 * gnuplot's title and empty groups, definitions nothing refers to, and
 * path data rewritten relative to 0.1 unit (a tenth of a pixel at the
 * figure's own size) */
void rp_svg_compact(FILE *f, const char *svg, size_t n);

#endif
