/* test_sha256.c - SHA-256 (src/sha256.c) against the FIPS 180-2
 * examples and against Python's hashlib at the padding's boundaries: 55
 * bytes (the length fits the block), 56 (it needs a second block), 63,
 * 64, 65, 119, 120, 128 and 1000 (many blocks); fed in pieces as in
 * one; and a file, read in pieces.  (tests/plot/report.sh compares
 * scripts of these lengths with hashlib as the tests run.) */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "sha256.h"

static void hex_is(const void *data, size_t n, const char *want)
{
    char got[65];
    drl_sha256_hex(data, n, got);
    assert_string_equal(got, want);
}

/* FIPS 180-2 appendix B: one block, two blocks, a million 'a' */
static void test_fips_examples(void **st)
{
    (void)st;
    hex_is("abc", 3, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    const char *two = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    hex_is(two, strlen(two), "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    char *m = malloc(1000000);
    assert_non_null(m);
    memset(m, 'a', 1000000);
    hex_is(m, 1000000, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    free(m);
}

/* the bytes (7 i + 3) mod 256, i < n; the digests printed by
 *   python3 -c "import hashlib; print(hashlib.sha256(bytes((i*7+3)&255
 *               for i in range(N))).hexdigest())" */
static const struct { size_t n; const char *hex; } boundary[] = {
    {0, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"},
    {1, "084fed08b978af4d7d196a7446a86b58009e636b611db16211b65a9aadff29c5"},
    {55, "e7313d333c272e639f790978283f9eb392e843d0f29b7016828bb1daa4aac70b"},
    {56, "4324d65f3c103567f5589c710bc08f8523f929a9272e3af36fc968e52abc6c27"},
    {57, "35df609437dcfea3279283ab79fd554e2bf78f8f7ae2de532d8ee300b09e8f73"},
    {63, "81c80242132f230c3bd41b3e63bbcff16107339549214a99614ff26664625055"},
    {64, "39e3d7b6b5d075d37d053ad89b24b41bef4f3c29760c84447cab3f3be1882241"},
    {65, "aacca6ff74fdbb296d165a45cecfa04e5127bc008770fbbdd48006f2d2fae95e"},
    {119, "9ce7368e4daf32341631b492e80359dc9f594b48453cd0dd5bf0b19279cc177e"},
    {120, "7836b787757e95e58b3ca5aec90b1b004e8deba1e50e9675af9cabf1a13a04b5"},
    {128, "d2742f1f4ac6bb7ca2b239ee18402ba8b3f9f8e652d2a72973c2b9ba11c08cf6"},
    {1000, "1e9bc38cbf860b9ec31918b065f9b52476c549a782e0e7990bed8ce3868d2371"},
};

static unsigned char pattern[1000];

static void test_padding_boundaries_match_hashlib(void **st)
{
    (void)st;
    for (size_t k = 0; k < sizeof boundary / sizeof boundary[0]; k++)
        hex_is(pattern, boundary[k].n, boundary[k].hex);
}

/* every split of a message into two updates, and byte by byte, gives the
 * digest of one update */
static void test_pieces_equal_whole(void **st)
{
    (void)st;
    unsigned char whole[32], part[32];
    drl_sha256 c;
    drl_sha256_init(&c);
    drl_sha256_update(&c, pattern, 200);
    drl_sha256_final(&c, whole);
    for (size_t cut = 0; cut <= 200; cut++) {
        drl_sha256_init(&c);
        drl_sha256_update(&c, pattern, cut);
        drl_sha256_update(&c, pattern + cut, 200 - cut);
        drl_sha256_final(&c, part);
        assert_memory_equal(part, whole, 32);
    }
    drl_sha256_init(&c);
    for (size_t i = 0; i < 200; i++) drl_sha256_update(&c, pattern + i, 1);
    drl_sha256_final(&c, part);
    assert_memory_equal(part, whole, 32);
}

/* a file read in pieces (over 16 KB: several reads) hashes as its bytes
 * do; one that cannot be opened is -1 */
static void test_a_file_hashes_as_its_bytes(void **st)
{
    (void)st;
    static unsigned char data[40000];
    for (size_t i = 0; i < sizeof data; i++) data[i] = (unsigned char)(i * 7 + i / 251);
    char path[] = "/tmp/drl_sha256_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, sizeof data, f), sizeof data);
    assert_int_equal(fclose(f), 0);
    char a[65], b[65];
    drl_sha256_hex(data, sizeof data, a);
    assert_int_equal(drl_sha256_file(path, b), 0);
    assert_string_equal(a, b);
    remove(path);
    assert_int_equal(drl_sha256_file(path, b), -1);
}

int main(void)
{
    for (size_t i = 0; i < sizeof pattern; i++) pattern[i] = (unsigned char)((i * 7 + 3) & 255);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fips_examples),
        cmocka_unit_test(test_padding_boundaries_match_hashlib),
        cmocka_unit_test(test_pieces_equal_whole),
        cmocka_unit_test(test_a_file_hashes_as_its_bytes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
