/* SHA3-256 (Keccak-f[1600], rate 136 bytes) and HMAC over it; see sha3.h for why it is here. */
#include "sha3.h"

#include <string.h>

#define RATE 136 /* bytes absorbed per permutation for a 256-bit digest */

static const uint64_t ROUND_CONSTANTS[24] = {
    0x0000000000000001ULL, 0x0000000000008082ULL, 0x800000000000808aULL, 0x8000000080008000ULL,
    0x000000000000808bULL, 0x0000000080000001ULL, 0x8000000080008081ULL, 0x8000000000008009ULL,
    0x000000000000008aULL, 0x0000000000000088ULL, 0x0000000080008009ULL, 0x000000008000000aULL,
    0x000000008000808bULL, 0x800000000000008bULL, 0x8000000000008089ULL, 0x8000000000008003ULL,
    0x8000000000008002ULL, 0x8000000000000080ULL, 0x000000000000800aULL, 0x800000008000000aULL,
    0x8000000080008081ULL, 0x8000000000008080ULL, 0x0000000080000001ULL, 0x8000000080008008ULL};
static const unsigned ROTATIONS[24] = {1, 3, 6, 10, 15, 21, 28, 36, 45, 55, 2, 14,
                                       27, 41, 56, 8, 25, 43, 62, 18, 39, 61, 20, 44};
static const unsigned LANES[24] = {10, 7, 11, 17, 18, 3, 5, 16, 8, 21, 24, 4,
                                   15, 23, 19, 13, 12, 2, 20, 14, 22, 9, 6, 1};

static uint64_t rotl(uint64_t x, unsigned n) { return (x << n) | (x >> (64 - n)); }

static void keccak_f(uint64_t s[25]) {
    for (int round = 0; round < 24; round++) {
        uint64_t c[5];
        for (int x = 0; x < 5; x++) c[x] = s[x] ^ s[x + 5] ^ s[x + 10] ^ s[x + 15] ^ s[x + 20];
        for (int x = 0; x < 5; x++) {
            uint64_t d = c[(x + 4) % 5] ^ rotl(c[(x + 1) % 5], 1);
            for (int y = 0; y < 25; y += 5) s[y + x] ^= d;
        }
        uint64_t t = s[1];
        for (int i = 0; i < 24; i++) {
            uint64_t next = s[LANES[i]];
            s[LANES[i]] = rotl(t, ROTATIONS[i]);
            t = next;
        }
        for (int y = 0; y < 25; y += 5) {
            uint64_t row[5];
            for (int x = 0; x < 5; x++) row[x] = s[y + x];
            for (int x = 0; x < 5; x++) s[y + x] = row[x] ^ (~row[(x + 1) % 5] & row[(x + 2) % 5]);
        }
        s[0] ^= ROUND_CONSTANTS[round];
    }
}

typedef struct {
    uint64_t state[25];
    size_t used; /* bytes of the current block absorbed so far */
} sha3_ctx;

static void absorb(sha3_ctx *ctx, const uint8_t *data, size_t len) {
    for (size_t i = 0; i < len; i++) {
        ctx->state[ctx->used / 8] ^= (uint64_t)data[i] << (8 * (ctx->used % 8));
        if (++ctx->used == RATE) {
            keccak_f(ctx->state);
            ctx->used = 0;
        }
    }
}

static void finish(sha3_ctx *ctx, uint8_t out[SHA3_256_BYTES]) {
    ctx->state[ctx->used / 8] ^= (uint64_t)0x06 << (8 * (ctx->used % 8)); /* SHA-3 domain bits + pad start */
    ctx->state[(RATE - 1) / 8] ^= (uint64_t)0x80 << (8 * ((RATE - 1) % 8));
    keccak_f(ctx->state);
    for (size_t i = 0; i < SHA3_256_BYTES; i++) out[i] = (uint8_t)(ctx->state[i / 8] >> (8 * (i % 8)));
}

void sha3_256(const uint8_t *data, size_t len, uint8_t out[SHA3_256_BYTES]) {
    sha3_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    absorb(&ctx, data, len);
    finish(&ctx, out);
}

void hmac_sha3_256(const uint8_t *key, size_t key_len, const uint8_t *data, size_t len,
                   uint8_t out[SHA3_256_BYTES]) {
    uint8_t block[RATE] = {0}, pad[RATE], inner[SHA3_256_BYTES];
    if (key_len > RATE) sha3_256(key, key_len, block); /* long keys are hashed first (RFC 2104) */
    else memcpy(block, key, key_len);
    sha3_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    for (size_t i = 0; i < RATE; i++) pad[i] = block[i] ^ 0x36;
    absorb(&ctx, pad, RATE);
    absorb(&ctx, data, len);
    finish(&ctx, inner);
    memset(&ctx, 0, sizeof ctx);
    for (size_t i = 0; i < RATE; i++) pad[i] = block[i] ^ 0x5c;
    absorb(&ctx, pad, RATE);
    absorb(&ctx, inner, sizeof inner);
    finish(&ctx, out);
}
