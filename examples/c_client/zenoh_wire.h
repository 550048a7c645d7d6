/* The part of the Zenoh 1.x wire protocol (version 0x09) that a twin participant needs, over TCP, in plain C.
 *
 * Why not zenoh-pico: it has no user-password authentication (its Z_CONFIG_USER_KEY and
 * Z_CONFIG_PASSWORD_KEY are defined and read by nothing), and every twin run admits only peers that present
 * the run's user and password. So this file speaks the protocol itself: a client-mode unicast session
 * (InitSyn/InitAck/OpenSyn/OpenAck with the usrpwd extension), reliable frames, keep-alives, declarations
 * of a queryable and a liveliness token, and the Request/Response/ResponseFinal exchange of queries. It does
 * nothing else: no scouting, no subscribers, no fragmentation on send, no QoS priorities, no TLS.
 */
#ifndef TWIN_ZENOH_WIRE_H
#define TWIN_ZENOH_WIRE_H

#include <stddef.h>
#include <stdint.h>

#define ZW_KEY_MAX 512
#define ZW_ERR_MAX 256

typedef struct zw_keyexpr zw_keyexpr; /* a key expression the other side declared, by id */

typedef struct {
    int fd;
    uint8_t zid[16];
    uint64_t next_sn;        /* sequence number of the next reliable frame we send */
    uint64_t sn_mask;        /* the negotiated resolution of sequence numbers */
    uint16_t batch_size;     /* the largest batch the other side takes */
    int64_t last_sent_ms;    /* when we last wrote anything: keep-alives fill silences */
    zw_keyexpr *keyexprs;    /* mappings declared by the other side */
    uint8_t *rx;             /* bytes read from the socket, not yet cut into batches */
    size_t rx_len;
    uint8_t *batch;          /* the batch being read */
    uint8_t *whole;          /* a network message reassembled from fragments */
    size_t whole_len;
    const uint8_t *region;   /* network messages still to read: in batch, or in whole */
    size_t region_len, region_pos;
    int warned;              /* an unknown message was reported once on stderr */
    char error[ZW_ERR_MAX];  /* why the last call failed, one line */
} zw_session;

typedef struct {
    uint64_t id;             /* the request id the response must name */
    char key[ZW_KEY_MAX];    /* the query's key expression, resolved to text */
    const uint8_t *payload;  /* the query's body (valid until the next zw_next_query) */
    size_t payload_len;
} zw_query;

/* Connects to ENDPOINT ("tcp/HOST:PORT") and opens a session with USER and PASSWORD (either NULL: none).
 * 0 on success; -1 with session->error set. */
int zw_open(zw_session *session, const char *endpoint, const char *user, const char *password, int timeout_ms);

int zw_declare_queryable(zw_session *session, uint32_t id, const char *key);
int zw_declare_token(zw_session *session, uint32_t id, const char *key);
int zw_undeclare_token(zw_session *session, uint32_t id);

/* Waits up to TIMEOUT_MS for the next query (sending keep-alives meanwhile): 1 a query, 0 none in time,
 * -1 the session is gone (error set). */
int zw_next_query(zw_session *session, zw_query *query, int timeout_ms);

/* A reply to the query (key: the query's), then zw_final to end it; an error reply likewise. */
int zw_reply(zw_session *session, uint64_t id, const char *key, const char *json, size_t len);
int zw_reply_err(zw_session *session, uint64_t id, const char *json, size_t len);
int zw_final(zw_session *session, uint64_t id);

void zw_close(zw_session *session);

#endif
