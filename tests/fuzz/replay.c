/*
 * replay.c - a main() for the libFuzzer targets without libFuzzer: each
 * file named (folders walked, dot files skipped) is handed to the target's
 * LLVMFuzzerTestOneInput once.  Built with the target and -DFUZZ_REPLAY
 * under ASan+UBSan (`make fuzz-replay`): the seed corpora and every fixed
 * crash stay fixed.
 */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz.h"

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
    if (err || n > FUZZ_MAX_INPUT) {
        /* the target would skip it: a seed that tests nothing is an error */
        fprintf(stderr, "replay: %s: %s\n", path,
                err ? "cannot read" : "larger than FUZZ_MAX_INPUT");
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
    /* a crash ends the process under the sanitizers: each input counted
     * came through; a path that cannot be read is the one failure */
    fprintf(stderr, "replay %s: %d passed, %d failed\n", argv[0], count, fail);
    return fail;
}
