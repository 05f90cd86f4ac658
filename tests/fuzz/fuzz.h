/* fuzz.h - what the fuzz targets (fuzz_*.c) and the replay driver share */
#ifndef DRL_FUZZ_H
#define DRL_FUZZ_H

#include <stddef.h>
#include <stdint.h>

/* inputs past this are skipped by the targets (and refused by the
 * replay); `make fuzz` passes -max_len up to it */
#define FUZZ_MAX_INPUT (1024 * 1024)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#endif
