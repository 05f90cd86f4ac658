/* json.c - text built in memory: a growing buffer, numbers that read
 * back exactly, and JSON strings that always parse */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "syntax.h"

void sb_add(sbuf *s, const char *fmt, ...)
{
    if (s->bad) return;
    va_list ap;
    for (;;) {
        /* an empty buffer has no b to offset (NULL + 0 is undefined) */
        va_start(ap, fmt);
        int k = s->b ? vsnprintf(s->b + s->n, s->cap - s->n, fmt, ap)
                     : vsnprintf(NULL, 0, fmt, ap);
        va_end(ap);
        if (k < 0) { s->bad = 1; return; }
        if (s->n + (size_t)k < s->cap) { s->n += (size_t)k; return; }
        size_t cap = s->cap ? 2 * s->cap : 4096;
        while (cap <= s->n + (size_t)k) cap *= 2;
        char *nb = realloc(s->b, cap);
        if (!nb) { s->bad = 1; return; }
        s->b = nb;
        s->cap = cap;
    }
}

void sb_free(sbuf *s)
{
    free(s->b);
    s->b = NULL;
    s->n = s->cap = 0;
    s->bad = 0;
}

void sb_num(sbuf *s, double x)
{
    char buf[40];
    for (int p = 6; p <= 17; p++) {
        snprintf(buf, sizeof buf, "%.*g", p, x);
        if (strtod(buf, NULL) == x) break;
    }
    sb_add(s, "%s", buf);
}

/* the length of a valid UTF-8 sequence at t, 0 when it is not one */
static int utf8_len(const unsigned char *t)
{
    int n = t[0] >= 0xF0 && t[0] <= 0xF4 ? 4
            : t[0] >= 0xE0               ? 3
            : t[0] >= 0xC2 && t[0] < 0xE0 ? 2 : 0;
    for (int i = 1; i < n; i++)
        if ((t[i] & 0xC0) != 0x80) return 0;
    return n;
}

void js_str(sbuf *s, const char *t)
{
    sb_add(s, "\"");
    for (const unsigned char *p = (const unsigned char *)t; *p;) {
        unsigned char c = *p;
        if (c == '"' || c == '\\') sb_add(s, "\\%c", c);
        else if (c == '\n') sb_add(s, "\\n");
        else if (c < 0x20) sb_add(s, "\\u%04x", c);
        else if (c < 0x80) sb_add(s, "%c", c);
        else {
            int n = utf8_len(p);
            if (n) sb_add(s, "%.*s", n, (const char *)p);
            else sb_add(s, "\\ufffd");
            p += n ? n : 1;
            continue;
        }
        p++;
    }
    sb_add(s, "\"");
}

void js_num(sbuf *s, double x)
{
    if (isfinite(x)) sb_num(s, x);
    else sb_add(s, "null");
}

void js_field(sbuf *s, const char *key, double x)
{
    sb_add(s, ", \"%s\": ", key);
    js_num(s, x);
}

int sb_write(const sbuf *s, const char *path)
{
    FILE *f = fopen(path, "w");
    int bad = !f || s->bad || fwrite(s->b, 1, s->n, f) != s->n;
    if (f && fclose(f)) bad = 1;
    return bad ? -1 : 0;
}
