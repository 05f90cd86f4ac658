/*
 * fuzz_lang.c - libFuzzer target for the .drl language layer.
 *
 * Each input is a script: it is parsed and checked (check_only = 1, no
 * simulation), and every diagnostic is formatted with drl_diag_format;
 * then the same text is typed into a REPL session, line by line.
 *
 * `make fuzz` builds it with clang -fsanitize=fuzzer,address,undefined and
 * runs it on tests/fuzz/corpus plus the generated large seeds
 * (gen_large.py); `make fuzz-replay` builds it with replay.c instead of
 * libFuzzer (-DFUZZ_REPLAY, gcc ASan+UBSan) and replays the seeds and
 * tests/fuzz/crashes.
 *
 * FUZZ_STDLIB is where `use "thesis"` is found; the default "stdlib" is
 * relative, so run from the repository root.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz.h"
#include "lang.h"

#ifndef FUZZ_STDLIB
#define FUZZ_STDLIB "stdlib"
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > FUZZ_MAX_INPUT) return 0;
    char *text = malloc(size + 1);
    if (!text) return 0;
    if (size) memcpy(text, data, size);
    text[size] = 0;

    drl_script_opts o;
    memset(&o, 0, sizeof o);
    o.stdlib_dir = FUZZ_STDLIB;
    o.check_only = 1;
    o.out = NULL;

    drl_script *s = drl_script_new(&o);
    if (s) {
        (void)drl_script_run_text(s, "fuzz.drl", text);
        char buf[1024];
        int n = drl_script_ndiags(s);
        for (int i = 0; i < n; i++) {
            const drl_diag *d = drl_script_diag(s, i);
            if (!d) continue;
            size_t k = drl_diag_format(d, buf, sizeof buf);
            /* the result must be a terminated string within the buffer */
            if (k >= sizeof buf || strlen(buf) != k) abort();
            /* and the formatter must cope with a tiny buffer too */
            char small[8];
            (void)drl_diag_format(d, small, sizeof small);
        }
        drl_script_free(s);
    }
    /* the same text typed into a REPL session, line by line: the REPL's
     * parse mode, continuation and redefinition paths */
    s = drl_repl_new(&o);
    if (s) {
        char *acc = malloc(size + 2);
        size_t alen = 0;
        const char *p = text;
        while (acc && *p) {
            const char *nl = strchr(p, '\n');
            size_t l = nl ? (size_t)(nl - p) : strlen(p);
            memcpy(acc + alen, p, l);
            alen += l;
            acc[alen++] = '\n';
            acc[alen] = 0;
            int incomplete = 0;
            char open = 0;
            (void)drl_repl_feed(s, acc, &incomplete, &open);
            if (!incomplete) alen = 0;
            p = nl ? nl + 1 : p + l;
        }
        free(acc);
        drl_script_free(s);
    }
    free(text);
    return 0;
}
