/*
 * fuzz_strata.c - libFuzzer target for the stratdata(...) reader: the
 * builtin reads the file and hands its text to drl_strata_parse
 * (src/plant/rock.c), as here; a table it accepts must pass
 * drl_strata_check and be searchable.
 */
#include <stdlib.h>
#include <string.h>

#include "drl.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > FUZZ_MAX_INPUT) return 0;
    char *text = malloc(size + 1);
    if (!text) return 0;
    if (size) memcpy(text, data, size);
    text[size] = 0; /* as drl_read_text gives it (a NUL inside ends it) */
    drl_strata *s = malloc(sizeof *s);
    if (!s) {
        free(text);
        return 0;
    }
    drl_err e;
    if (drl_strata_parse(s, text, "fuzz.txt", &e) == DRL_OK) {
        if (s->n < 1 || s->n > DRL_STRATA_MAX) abort();
        if (drl_strata_check(s, &e) != DRL_OK) abort();
        int hint = 0;
        for (int i = 0; i < s->n; i++) {
            hint = drl_strata_find(s, s->top[i], hint);
            if (hint < 0 || hint >= s->n) abort();
        }
    } else if (!e.msg[0]) {
        abort(); /* an error always says what */
    }
    free(s);
    free(text);
    return 0;
}
