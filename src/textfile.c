/* textfile.c - reading a whole text file, with the checks every reader
 * of scripts and tables needs */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "drl.h"

char *drl_read_text(const char *path, size_t max, size_t *len, drl_err *err)
{
    /* only regular files: a FIFO or a device could block or never end */
    struct stat sb;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode)) {
        drl_err_set(err, DRL_EIO, "cannot read '%s': not a regular file", path);
        return NULL;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        drl_err_set(err, DRL_EIO, "cannot read '%s': %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    int too_big = 0;
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0) break;
        if (n > max) {
            too_big = 1;
            break;
        }
        if (n + 1 >= cap) {
            char *nb = realloc(buf, cap *= 2);
            if (!nb) free(buf);
            buf = nb;
        }
    }
    int bad = ferror(f);
    fclose(f);
    if (!buf || bad || too_big) {
        if (!buf)
            drl_err_set(err, DRL_ENOMEM, "cannot read '%s': out of memory", path);
        else if (too_big)
            drl_err_set(err, DRL_EIO, "cannot read '%s': larger than %zu bytes",
                        path, max);
        else
            drl_err_set(err, DRL_EIO, "cannot read '%s': read error", path);
        free(buf);
        return NULL;
    }
    buf[n] = 0;
    if (memchr(buf, 0, n)) {
        free(buf);
        drl_err_set(err, DRL_EPARSE,
                    "'%s' is not a text file (it holds a NUL byte)", path);
        return NULL;
    }
    if (len) *len = n;
    return buf;
}
