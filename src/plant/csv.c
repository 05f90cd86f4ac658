/* csv.c - the run log columns and their CSV form */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "drl.h"

const char *const drl_col_names[DRL_NCOLS] = {
    "t", "depth", "feed_cmd", "feed", "rpm_cmd", "rpm",
    "rop", "prot", "rn", "mode", "mse"};
const char *const drl_col_units[DRL_NCOLS] = {
    "s", "ft", "psi", "psi", "rpm", "rpm", "ft/hr", "psi", "in/rev", "", "psi"};
/* as a figure's axis names them: in words, with the thesis' symbol */
const char *const drl_col_words[DRL_NCOLS] = {
    "time", "depth", "feed pressure command", "feed pressure",
    "rotary speed command", "rotary speed", "penetration rate ROP",
    "rotation pressure Prot", "penetration per revolution R/N",
    "mode (0 R/N, 1 Prot control)", "mechanical specific energy MSE"};

const size_t drl_col_offset[DRL_NCOLS] = {
    offsetof(drl_row, t), offsetof(drl_row, depth), offsetof(drl_row, feed_cmd),
    offsetof(drl_row, feed), offsetof(drl_row, rpm_cmd), offsetof(drl_row, rpm),
    offsetof(drl_row, rop), offsetof(drl_row, prot), offsetof(drl_row, rn),
    offsetof(drl_row, mode), offsetof(drl_row, mse)};

double drl_row_get(const drl_row *r, int col)
{
    switch (col) {
    case 0: return r->t;
    case 1: return r->depth;
    case 2: return r->feed_cmd;
    case 3: return r->feed;
    case 4: return r->rpm_cmd;
    case 5: return r->rpm;
    case 6: return r->rop;
    case 7: return r->prot;
    case 8: return r->rn;
    case 9: return r->mode;
    case 10: return r->mse;
    }
    return NAN;
}

int drl_col_index(const char *name)
{
    for (int i = 0; i < DRL_NCOLS; i++)
        if (strcmp(name, drl_col_names[i]) == 0) return i;
    return -1;
}

int drl_csv_header(FILE *f)
{
    for (int i = 0; i < DRL_NCOLS; i++)
        if (fputs(drl_col_names[i], f) < 0 ||
            fputc(i + 1 < DRL_NCOLS ? ',' : '\n', f) < 0)
            return -1;
    return 0;
}

int drl_csv_row(FILE *f, const drl_row *r)
{
    int n = fprintf(f, "%.6f,%.6f,%.3f,%.3f,%.3f,%.3f,%.4f,%.3f,%.5f,%d,%.7g\n",
                    r->t, r->depth, r->feed_cmd, r->feed, r->rpm_cmd, r->rpm,
                    r->rop, r->prot, r->rn, (int)r->mode, r->mse);
    return n < 0 ? -1 : 0;
}

int drl_csv_sink(void *file, const drl_row *row)
{
    return drl_csv_row((FILE *)file, row);
}
