/* units.c - dimensions and unit names; values live in canonical units
 * (ft, s, psi, rev, lbf, A, V): the thesis' own, SI converted at the edge */
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "syntax.h"

const dim DIM_NONE = {{0}};
const dim DIM_PSI = {{0, 0, 1, 0, 0, 0, 0}};
const dim DIM_RPM = {{0, -1, 0, 1, 0, 0, 0}};
const dim DIM_FT = {{1, 0, 0, 0, 0, 0, 0}};
const dim DIM_S = {{0, 1, 0, 0, 0, 0, 0}};
const dim DIM_FTHR = {{1, -1, 0, 0, 0, 0, 0}};
const dim DIM_INREV = {{1, 0, 0, -1, 0, 0, 0}};
const dim DIM_RPMPSI = {{0, -1, -1, 1, 0, 0, 0}};
const dim DIM_HZ = {{0, -1, 0, 0, 0, 0, 0}};

/* exact by definition: the international foot (1959), the avoirdupois
 * pound-force under standard gravity, the psi that follows from them
 * (to 13 figures), standard gravity for the kilogram-force */
#define M_PER_FT 0.3048
#define N_PER_LBF 4.4482216152605
#define PA_PER_PSI 6894.757293168
#define N_PER_KGF 9.80665

#define LEN {{1, 0, 0, 0, 0, 0, 0}}
#define TIME {{0, 1, 0, 0, 0, 0, 0}}
#define PRES {{0, 0, 1, 0, 0, 0, 0}}
#define FORCE {{0, 0, 0, 0, 1, 0, 0}}

static const struct {
    const char *name;
    double scale; /* canonical units per one of these */
    dim d;
} units[] = {
    {"psi", 1.0, PRES},
    {"ft", 1.0, LEN},
    {"in", 1.0 / 12.0, LEN},
    {"s", 1.0, TIME},
    {"ms", 1e-3, TIME},
    {"min", 60.0, TIME},
    {"hr", 3600.0, TIME},
    {"Hz", 1.0, {{0, -1, 0, 0, 0, 0, 0}}},
    {"rev", 1.0, {{0, 0, 0, 1, 0, 0, 0}}},
    {"rpm", 1.0 / 60.0, {{0, -1, 0, 1, 0, 0, 0}}},
    {"lbf", 1.0, FORCE},
    {"A", 1.0, {{0, 0, 0, 0, 0, 1, 0}}},
    {"V", 1.0, {{0, 0, 0, 0, 0, 0, 1}}},
    /* SI and the oilfield units loggers write; torque, m/h, rev/min and
     * mm/rev compose from these ("kN*m", "kN·m") */
    {"m", 1.0 / M_PER_FT, LEN},
    {"cm", 1e-2 / M_PER_FT, LEN},
    {"mm", 1e-3 / M_PER_FT, LEN},
    {"km", 1e3 / M_PER_FT, LEN},
    {"h", 3600.0, TIME},
    {"Pa", 1.0 / PA_PER_PSI, PRES},
    {"kPa", 1e3 / PA_PER_PSI, PRES},
    {"MPa", 1e6 / PA_PER_PSI, PRES},
    {"bar", 1e5 / PA_PER_PSI, PRES},
    {"N", 1.0 / N_PER_LBF, FORCE},
    {"daN", 10.0 / N_PER_LBF, FORCE},
    {"kN", 1e3 / N_PER_LBF, FORCE},
    {"klbf", 1e3, FORCE},
    {"kgf", N_PER_KGF / N_PER_LBF, FORCE},
    {"tf", 1e3 * N_PER_KGF / N_PER_LBF, FORCE},   /* tonne-force */
    {"kkgf", 1e3 * N_PER_KGF / N_PER_LBF, FORCE}, /* the same, as logged */
};

/* a REPL session of 20 000 names asks for a suggestion on every unknown
 * name: rows stop once no later one can come back under k */
int sx_edit_distance(const char *a, int la, const char *b, int lb, int k)
{
    if (la > 40 || lb > 40 || la - lb > k || lb - la > k) return k + 1;
    int r0[41], r1[41], r2[41], *pp = r0, *prev = r1, *row = r2;
    for (int j = 0; j <= lb; j++) prev[j] = j;
    for (int i = 1; i <= la; i++) {
        row[0] = i;
        int lo = row[0];
        for (int j = 1; j <= lb; j++) {
            int c = prev[j - 1] + (a[i - 1] != b[j - 1]);
            if (prev[j] + 1 < c) c = prev[j] + 1;
            if (row[j - 1] + 1 < c) c = row[j - 1] + 1;
            /* 'prto' for 'prot' is one slip, not two */
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                pp[j - 2] + 1 < c)
                c = pp[j - 2] + 1;
            row[j] = c;
            if (c < lo) lo = c;
        }
        /* a swap reaches back two rows: stop only when both are past k */
        int plo = prev[0];
        for (int j = 1; j <= lb; j++) if (prev[j] < plo) plo = prev[j];
        if (lo > k && plo > k) return k + 1;
        int *t = pp;
        pp = prev;
        prev = row;
        row = t;
    }
    return prev[lb] > k ? k + 1 : prev[lb];
}

const char *sx_nearest(const char *s, int len, const char *const *cands,
                       int n)
{
    const char *best = NULL;
    int k = len > 4 ? 2 : 1, bd = k + 1;
    for (int i = 0; i < n; i++) {
        if (!cands[i]) continue;
        int d = sx_edit_distance(s, len, cands[i], (int)strlen(cands[i]), k);
        /* 'b' is not a slip of 'a': a suggestion keeps a letter */
        if (d < bd && d < len) { bd = d; best = cands[i]; }
    }
    return best;
}

/* loggers run a torque's units together: its composed spelling */
static const struct { const char *as, *is; } joined[] = {
    {"Nm", "N*m"}, {"kNm", "kN*m"}, {"ftlbf", "ft*lbf"}, {"ftlb", "ft*lbf"},
    {"lbfft", "lbf*ft"}, {"klbfft", "klbf*ft"}, {"mh", "m/h"}, {"fth", "ft/h"},
};

const char *un_nearest(const char *s, int len)
{
    enum { NU = sizeof units / sizeof units[0] };
    /* one letter ('x') is near every one-letter unit: no suggestion */
    if (len < 2) return NULL;
    /* 'kpa', 'KN': only the case slipped */
    for (size_t i = 0; i < NU; i++)
        if ((int)strlen(units[i].name) == len &&
            !strncasecmp(units[i].name, s, (size_t)len))
            return units[i].name;
    for (size_t i = 0; i < sizeof joined / sizeof joined[0]; i++)
        if ((int)strlen(joined[i].as) == len &&
            !memcmp(joined[i].as, s, (size_t)len))
            return joined[i].is;
    /* and 'm', 'N', 'h' are one edit from any two-letter slip ('xm'):
     * a suggestion has at least two letters */
    const char *names[NU];
    int n = 0;
    for (size_t i = 0; i < NU; i++)
        if (units[i].name[1]) names[n++] = units[i].name;
    return sx_nearest(s, len, names, n);
}

int un_lookup(const char *name, size_t len, double *scale, dim *d)
{
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
        if (strlen(units[i].name) == len &&
            memcmp(units[i].name, name, len) == 0) {
            *scale = units[i].scale;
            *d = units[i].d;
            return 1;
        }
    return 0;
}

int dim_eq(dim a, dim b) { return memcmp(&a, &b, sizeof a) == 0; }
int dim_none(dim a) { return dim_eq(a, DIM_NONE); }

dim dim_mul(dim a, dim b)
{
    for (int i = 0; i < D_N; i++) a.e[i] = (int8_t)(a.e[i] + b.e[i]);
    return a;
}

dim dim_div(dim a, dim b)
{
    for (int i = 0; i < D_N; i++) a.e[i] = (int8_t)(a.e[i] - b.e[i]);
    return a;
}

dim dim_pow(dim a, int k)
{
    for (int i = 0; i < D_N; i++) a.e[i] = (int8_t)(a.e[i] * k);
    return a;
}

/* how a dimension is shown: the thesis' own units first */
static const struct {
    dim d;
    const char *name;
    double factor; /* shown = canonical * factor */
} shows[] = {
    {{{0, 0, 1, 0, 0, 0, 0}}, "psi", 1.0},
    {{{0, -1, 0, 1, 0, 0, 0}}, "rpm", 60.0},
    {{{1, 0, 0, 0, 0, 0, 0}}, "ft", 1.0},
    {{{0, 1, 0, 0, 0, 0, 0}}, "s", 1.0},
    {{{1, -1, 0, 0, 0, 0, 0}}, "ft/hr", 3600.0},
    {{{1, 0, 0, -1, 0, 0, 0}}, "in/rev", 12.0},
    {{{0, -1, 0, 0, 0, 0, 0}}, "Hz", 1.0},
    {{{0, 0, 0, 1, 0, 0, 0}}, "rev", 1.0},
    {{{0, 0, 0, 0, 1, 0, 0}}, "lbf", 1.0},
    {{{0, 0, 0, 0, 0, 1, 0}}, "A", 1.0},
    {{{0, 0, 0, 0, 0, 0, 1}}, "V", 1.0},
    {{{0, -1, -1, 1, 0, 0, 0}}, "rpm/psi", 60.0},
    {{{0, 1, 1, -1, 0, 0, 0}}, "psi/rpm", 1.0 / 60.0},
    {{{0, 0, -1, 0, 1, 0, 0}}, "lbf/psi", 1.0},
    {{{1, 0, 0, 0, 1, 0, 0}}, "ft*lbf", 1.0},
    {{{1, 0, -1, 0, 1, 0, 0}}, "ft*lbf/psi", 1.0},
};

static const char *const base[D_N] = {"ft", "s", "psi", "rev", "lbf", "A", "V"};

const char *un_show(dim d, double *factor, char *buf, size_t n)
{
    *factor = 1.0;
    if (dim_none(d)) return "";
    for (size_t i = 0; i < sizeof shows / sizeof shows[0]; i++)
        if (dim_eq(shows[i].d, d)) {
            *factor = shows[i].factor;
            return shows[i].name;
        }
    /* compose: "num/den", each side joined by '*' */
    char side[2][64] = {"", ""};
    int terms[2] = {0, 0};
    for (int i = 0; i < D_N; i++) {
        int e = d.e[i];
        if (!e) continue;
        int j = e < 0, a = e < 0 ? -e : e;
        size_t k = strlen(side[j]);
        if (a > 1)
            snprintf(side[j] + k, sizeof side[j] - k, "%s%s^%d",
                     terms[j] ? "*" : "", base[i], a);
        else
            snprintf(side[j] + k, sizeof side[j] - k, "%s%s",
                     terms[j] ? "*" : "", base[i]);
        terms[j]++;
    }
    if (!terms[1]) snprintf(buf, n, "%s", side[0]);
    else if (terms[1] == 1)
        snprintf(buf, n, "%s/%s", terms[0] ? side[0] : "1", side[1]);
    else
        snprintf(buf, n, "%s/(%s)", terms[0] ? side[0] : "1", side[1]);
    return buf;
}

const char *un_dimname(dim d, char *buf, size_t n)
{
    static const struct { dim d; const char *name; } names[] = {
        {{{0, 0, 1, 0, 0, 0, 0}}, "pressure (psi)"},
        {{{0, -1, 0, 1, 0, 0, 0}}, "rotary speed (rpm)"},
        {{{1, 0, 0, 0, 0, 0, 0}}, "length (ft)"},
        {{{0, 1, 0, 0, 0, 0, 0}}, "time (s)"},
        {{{1, -1, 0, 0, 0, 0, 0}}, "penetration rate (ft/hr)"},
        {{{1, 0, 0, -1, 0, 0, 0}}, "penetration per revolution (in/rev)"},
        {{{0, -1, 0, 0, 0, 0, 0}}, "frequency (Hz)"},
        {{{0, 0, 0, 0, 1, 0, 0}}, "force (lbf)"},
        {{{1, 0, 0, 0, 1, 0, 0}}, "torque (ft*lbf)"},
    };
    if (dim_none(d)) return "a plain number";
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (dim_eq(names[i].d, d)) return names[i].name;
    double f;
    char tmp[64];
    snprintf(buf, n, "%s", un_show(d, &f, tmp, sizeof tmp));
    return buf;
}

dim un_col_dim(int col)
{
    switch (col) {
    case 0: return DIM_S;
    case 1: return DIM_FT;
    case 2: case 3: case 7: case 10: return DIM_PSI;
    case 4: case 5: return DIM_RPM;
    case 6: return DIM_FTHR;
    case 8: return DIM_INREV;
    default: return DIM_NONE;
    }
}

/* recorded values are in the core's units; values here are canonical */
double un_col_scale(int col)
{
    switch (col) {
    case 4: case 5: return 1.0 / 60.0;
    case 6: return 1.0 / 3600.0;
    case 8: return 1.0 / 12.0;
    default: return 1.0;
    }
}
