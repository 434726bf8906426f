/* jobkey.h - job keys and checksums (FNV-1a, 64 bit).
 *
 * A job key names what a job computes, not where it sits in a study: it is
 * the hash of the job's fully resolved sim_config as far as it decides the
 * results, namely
 *     the format tag "saccade-job-key/1" and the engine id key_engine_id(),
 *     the model mask, and for every model the job runs its name and every
 *     prm_table() key with the exact bit pattern of its double (and whether
 *     Bg_reduced was given),
 *     every inp_config field (doubles as bit patterns, ints as int32),
 *     t_end, dt, rtol, atol.
 * The study's name, the job's index or id and the sweep that produced it do
 * not enter, so the same job in another study, or at another place of the
 * same sweep, has the same key; any changed value (even by one ulp, or 0.0
 * against -0.0) gives another.  Derived parameter values are not hashed:
 * they follow from the others.  (kte, ltc, kme and lmc computed by the
 * derive_tendon / derive_passive switches are table keys and are hashed as
 * computed; the switches themselves are not, the values decide the run.
 * A fit's key adds them, src/run/fit_study.c: a fit moves tied settings.)  The test-only sim_config.fault is ignored.
 *
 * key_hash() is the checksum the runner's files use (the results cache, the
 * trajectory files, the shard manifests): FNV-1a over 64-bit little-endian
 * words (h = (h ^ word) * 0x100000001b3, then h ^= h >> 29 so that high-bit
 * differences reach the low bits), the trailing bytes one at a time as in
 * FNV-1a, then the length and splitmix64's finalizer.  Each step is a
 * bijection of h, so any one changed word or byte changes the hash.  It is a
 * checksum against damage and a key against mix-ups, not a cryptographic
 * hash.
 *
 * No function here allocates or fails. */
#ifndef KEY_JOBKEY_H
#define KEY_JOBKEY_H

#include <stddef.h>
#include <stdint.h>

#include "job/sim.h"

#define KEY_SEED UINT64_C(0xcbf29ce484222325) /* the FNV-1a 64 offset basis */

/* Continue the hash h (start with KEY_SEED) over p[0..n). */
uint64_t key_hash(uint64_t h, const void *p, size_t n);

/* The same hash fed in pieces of any size (a file as it is written):
 * key_init(&st, KEY_SEED), key_add() each piece, key_final() gives what one
 * key_hash() of the concatenation gives. */
typedef struct key_state {
    uint64_t h, len;
    unsigned char tail[8];
    unsigned ntail;
} key_state;
void key_init(key_state *st, uint64_t h);
void key_add(key_state *st, const void *p, size_t n);
uint64_t key_final(const key_state *st);

/* The engine id: SAC_VERSION "+" the build's short git commit (8 hex
 * digits, "unknown" without git) "." the first 8 hex digits of the SHA-256
 * of every source file and the Makefile ("0.1.0+1234abcd.5f3a9c01", at most
 * 23 characters; the Makefile computes it), or SAC_VERSION alone in a build
 * without it.  The hash changes with any change that can change a result,
 * committed or not.  It enters every job key and names the engine in the
 * results records and the shard manifests, so that results of different
 * builds never mix.  Static string. */
const char *key_engine_id(void);

/* The key of a finalized sim_config (see above). */
uint64_t key_job(const sim_config *cfg);

/* 16 lower-case hex digits and a NUL into buf (at least 17 bytes); returns buf. */
char *key_hex(uint64_t k, char *buf);

/* Parse 16 hex digits (exactly); returns 0 and sets *k, or -1. */
int key_parse(const char *text, uint64_t *k);

#endif
