/*
 * sha256.h - SHA-256 (FIPS 180-4): a report names the script it ran by
 * its hash, as sha256sum prints it.  Internal to drl (not in the public
 * headers); in the core because it is a pure function the core may use
 * too, and so its unit test links libdrl.a alone.
 */
#ifndef DRL_SHA256_H
#define DRL_SHA256_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    uint32_t h[8];
    uint64_t bytes;        /* message length so far */
    unsigned char buf[64]; /* a block being filled */
    size_t nbuf;
} drl_sha256;

void drl_sha256_init(drl_sha256 *c);
void drl_sha256_update(drl_sha256 *c, const void *data, size_t n);
/* the digest, 32 bytes; c is spent */
void drl_sha256_final(drl_sha256 *c, unsigned char out[32]);
/* the digest of data in lower-case hex, NUL-terminated */
void drl_sha256_hex(const void *data, size_t n, char hex[65]);
/* the digest of the file at path, as sha256sum prints it; 0, or -1 when
 * it cannot be opened or read */
int drl_sha256_file(const char *path, char hex[65]);

#endif
