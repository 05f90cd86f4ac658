/* arena.c - the language layer's one allocation funnel */
#include <stdlib.h>
#include <string.h>

#include "syntax.h"

struct ar_block {
    ar_block *next;
    size_t size, used;
    max_align_t data[];
};

#define AR_CHUNK (64 * 1024)

void *ar_alloc(arena *a, size_t n)
{
    n = (n + sizeof(max_align_t) - 1) / sizeof(max_align_t) *
        sizeof(max_align_t);
    if (a->limit && a->used + n > a->limit) return NULL;
    ar_block *b = a->head;
    if (!b || b->size - b->used < n) {
        size_t sz = n > AR_CHUNK ? n : AR_CHUNK;
        b = malloc(sizeof *b + sz);
        if (!b) return NULL;
        b->next = a->head;
        b->size = sz;
        b->used = 0;
        a->head = b;
    }
    void *p = (char *)b->data + b->used;
    b->used += n;
    a->used += n;
    memset(p, 0, n);
    return p;
}

char *ar_strndup(arena *a, const char *s, size_t n)
{
    char *p = ar_alloc(a, n + 1);
    if (p) {
        memcpy(p, s, n);
        p[n] = 0;
    }
    return p;
}

void ar_free(arena *a)
{
    ar_block *b = a->head;
    while (b) {
        ar_block *n = b->next;
        free(b);
        b = n;
    }
    a->head = NULL;
    a->used = 0;
}
