/*
 * fuzz_lang.c - libFuzzer target for the .drl language layer.
 *
 * Each input is a script: it is parsed and checked (check_only = 1, no
 * simulation), and every diagnostic is formatted with drl_diag_format.
 *
 * libFuzzer build (from the repository root):
 *   clang -std=c11 -D_DEFAULT_SOURCE -O1 -g -fsanitize=fuzzer,address,undefined \
 *     -Isrc -DFUZZ_STDLIB='"stdlib"' <CORE_SRC> tests/fuzz/fuzz_lang.c -lm -o fuzz_lang
 *   ./fuzz_lang -max_total_time=60 -timeout=5 /tmp/corpus_work tests/fuzz/corpus
 *
 * Replay build (no libFuzzer; gcc or clang with ASan+UBSan):
 *   gcc ... -DFUZZ_REPLAY ... -o replay && ./replay tests/fuzz/corpus [file...]
 *
 * FUZZ_STDLIB is where `use "thesis"` is found; the default "stdlib" is
 * relative, so run from the repository root.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "lang.h"

#ifndef FUZZ_STDLIB
#define FUZZ_STDLIB "stdlib"
#endif

#define FUZZ_MAX_INPUT (64 * 1024)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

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

#ifdef FUZZ_REPLAY
#include <dirent.h>
#include <stdio.h>
#include <sys/stat.h>

static int run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "replay: cannot open %s\n", path);
        return 1;
    }
    uint8_t *buf = malloc(FUZZ_MAX_INPUT + 1);
    if (!buf) {
        fclose(f);
        return 1;
    }
    size_t n = fread(buf, 1, FUZZ_MAX_INPUT + 1, f);
    int err = ferror(f);
    fclose(f);
    if (err) {
        fprintf(stderr, "replay: cannot read %s\n", path);
        free(buf);
        return 1;
    }
    LLVMFuzzerTestOneInput(buf, n);
    free(buf);
    return 0;
}

static int run_path(const char *path, int *count)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        fprintf(stderr, "replay: cannot stat %s\n", path);
        return 1;
    }
    if (!S_ISDIR(st.st_mode)) {
        (*count)++;
        return run_file(path);
    }
    DIR *d = opendir(path);
    if (!d) {
        fprintf(stderr, "replay: cannot open directory %s\n", path);
        return 1;
    }
    int fail = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue;
        size_t len = strlen(path) + strlen(e->d_name) + 2;
        char *sub = malloc(len);
        if (!sub) {
            fail = 1;
            break;
        }
        snprintf(sub, len, "%s/%s", path, e->d_name);
        fail |= run_path(sub, count);
        free(sub);
    }
    closedir(d);
    return fail;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s FILE_OR_DIR...\n", argv[0]);
        return 2;
    }
    int fail = 0, count = 0;
    for (int i = 1; i < argc; i++) fail |= run_path(argv[i], &count);
    fprintf(stderr, "replay: %d input(s)%s\n", count, fail ? ", with errors" : "");
    return fail;
}
#endif
