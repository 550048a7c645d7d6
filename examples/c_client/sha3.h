/* SHA3-256 and HMAC-SHA3-256 (FIPS 202, RFC 2104): Zenoh's user-password authentication proves the password
 * with an HMAC-SHA3-256 of it, keyed by the listener's nonce, and this client uses no library but libc. */
#ifndef TWIN_SHA3_H
#define TWIN_SHA3_H

#include <stddef.h>
#include <stdint.h>

#define SHA3_256_BYTES 32

void sha3_256(const uint8_t *data, size_t len, uint8_t out[SHA3_256_BYTES]);
void hmac_sha3_256(const uint8_t *key, size_t key_len, const uint8_t *data, size_t len,
                   uint8_t out[SHA3_256_BYTES]);

#endif
