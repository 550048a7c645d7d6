/* A client-mode Zenoh 1.x session over TCP; zenoh_wire.h says what it covers and why it exists.
 *
 * Wire format, as Zenoh 1.x (protocol version 0x09) lays it out:
 *  - on TCP every batch is a little-endian u16 length and that many bytes;
 *  - a batch holds transport messages; a FRAME's network messages run to the end of its batch;
 *  - integers are "zints": 7 bits a byte, low first, the top bit set on every byte but the last;
 *  - a message header is one byte: its id in the low 5 bits, flags above; Z (0x80) says extensions follow,
 *    each a header byte (id in the low 4 bits, 0x10 mandatory, encoding in 0x60: unit, zint or length-
 *    prefixed bytes, 0x80 another follows).
 */
#define _POSIX_C_SOURCE 200809L
#include "zenoh_wire.h"

#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "sha3.h"

#define PROTOCOL_VERSION 0x09
#define BATCH_MAX 65535
#define LEASE_S 10           /* how long the twin waits to hear from us before it drops the session */
#define KEEP_ALIVE_MS 1000   /* Zenoh sends a keep-alive every quarter lease; we do more often */

/* transport messages */
#define T_OAM 0x00
#define T_INIT 0x01
#define T_OPEN 0x02
#define T_CLOSE 0x03
#define T_KEEP_ALIVE 0x04
#define T_FRAME 0x05
#define T_FRAGMENT 0x06
#define FLAG_A 0x20 /* INIT, OPEN: an ack */
#define FLAG_S 0x40 /* INIT: sizes follow */
#define FLAG_T 0x40 /* OPEN: the lease is in seconds */
#define FLAG_R 0x20 /* FRAME: reliable */
#define FLAG_M_FRAGMENT 0x40 /* FRAGMENT: more fragments follow */
#define FLAG_Z 0x80

/* network messages */
#define N_OAM 0x1f
#define N_DECLARE 0x1e
#define N_PUSH 0x1d
#define N_REQUEST 0x1c
#define N_RESPONSE 0x1b
#define N_RESPONSE_FINAL 0x1a
#define N_INTEREST 0x19
#define FLAG_N 0x20 /* a key expression's text suffix follows */
#define FLAG_M 0x40 /* the key expression's id is the sender's */

/* declarations (inside DECLARE) */
#define D_KEYEXPR 0x00
#define D_UNKEYEXPR 0x01
#define D_QUERYABLE 0x04
#define D_TOKEN 0x06
#define D_UNTOKEN 0x07
#define D_FINAL 0x1a

/* data messages */
#define Z_PUT 0x01
#define Z_DEL 0x02
#define Z_QUERY 0x03
#define Z_REPLY 0x04
#define Z_ERR 0x05

#define EXT_UNIT 0x00
#define EXT_ZINT 0x20
#define EXT_ZBUF 0x40
#define EXT_AUTH 0x03   /* INIT/OPEN: authentication, a list of extensions of its own */
#define EXT_USRPWD 0x02 /* inside EXT_AUTH */
#define EXT_QUERY_BODY 0x03

#define ENCODING_APPLICATION_JSON 5
#define WHATAMI_CLIENT 2

/* Sequence numbers by resolution (u8, u16, u32, u64): as many bits as a zint of that many bytes holds */
static const uint64_t SN_MASKS[4] = {0x7f, 0x3fff, 0x0fffffff, 0x7fffffffffffffffULL};

struct zw_keyexpr {
    uint64_t id;
    char *key;
    zw_keyexpr *next;
};

/* ---- bytes out ---- */

typedef struct {
    uint8_t data[BATCH_MAX];
    size_t len;
    int overflow;
} writer;

static void w_u8(writer *w, uint8_t b) {
    if (w->len < sizeof w->data) w->data[w->len++] = b;
    else w->overflow = 1;
}

static void w_raw(writer *w, const void *p, size_t n) {
    if (n > sizeof w->data - w->len) {
        w->overflow = 1;
        return;
    }
    memcpy(w->data + w->len, p, n);
    w->len += n;
}

static void w_zint(writer *w, uint64_t v) {
    for (int i = 0; i < 8 && v >= 0x80; i++) {
        w_u8(w, (uint8_t)(v | 0x80));
        v >>= 7;
    }
    w_u8(w, (uint8_t)v); /* the ninth byte, if any, carries 8 bits */
}

static void w_bytes(writer *w, const void *p, size_t n) {
    w_zint(w, n);
    w_raw(w, p, n);
}

/* ---- bytes in ---- */

typedef struct {
    const uint8_t *p;
    size_t len, pos;
    int bad; /* read past the end, or a value out of range: the rest cannot be trusted */
} reader;

static uint8_t r_u8(reader *r) {
    if (r->pos >= r->len) {
        r->bad = 1;
        return 0;
    }
    return r->p[r->pos++];
}

static uint64_t r_zint(reader *r) {
    uint64_t v = 0;
    for (int shift = 0; shift < 63; shift += 7) {
        uint8_t b = r_u8(r);
        if (shift == 56) return v | ((uint64_t)b << 56);
        v |= (uint64_t)(b & 0x7f) << shift;
        if (!(b & 0x80)) return v;
    }
    return v;
}

static const uint8_t *r_bytes(reader *r, size_t *n) {
    uint64_t len = r_zint(r);
    if (r->bad || len > r->len - r->pos) {
        r->bad = 1;
        *n = 0;
        return NULL;
    }
    const uint8_t *at = r->p + r->pos;
    r->pos += (size_t)len;
    *n = (size_t)len;
    return at;
}

static void r_skip_exts(reader *r) {
    for (int more = 1; more && !r->bad;) {
        uint8_t h = r_u8(r);
        size_t n;
        if ((h & 0x60) == EXT_ZINT) r_zint(r);
        else if ((h & 0x60) == EXT_ZBUF) r_bytes(r, &n);
        more = h & 0x80;
    }
}

/* ---- helpers ---- */

static void fail(zw_session *s, const char *fmt, ...) {
    va_list args;
    va_start(args, fmt);
    vsnprintf(s->error, sizeof s->error, fmt, args);
    va_end(args);
}

static int64_t now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000 + t.tv_nsec / 1000000;
}

static void random_bytes(uint8_t *out, size_t n) {
    int fd = open("/dev/urandom", O_RDONLY);
    size_t got = 0;
    if (fd >= 0) {
        ssize_t r = read(fd, out, n);
        got = r > 0 ? (size_t)r : 0;
        close(fd);
    }
    for (uint64_t x = (uint64_t)now_ms() ^ ((uint64_t)getpid() << 32); got < n; got++) { /* no urandom */
        x = x * 6364136223846793005ULL + 1442695040888963407ULL;
        out[got] = (uint8_t)(x >> 56);
    }
}

static int send_all(zw_session *s, const uint8_t *p, size_t n) {
    while (n > 0) {
        ssize_t sent = send(s->fd, p, n, MSG_NOSIGNAL);
        if (sent < 0 && errno == EINTR) continue;
        if (sent <= 0) {
            fail(s, "the connection to the twin broke: %s", strerror(errno));
            return -1;
        }
        p += sent;
        n -= (size_t)sent;
    }
    s->last_sent_ms = now_ms();
    return 0;
}

static int send_batch(zw_session *s, const writer *w) {
    if (w->overflow || w->len > s->batch_size) {
        fail(s, "a message of ours does not fit in one Zenoh batch (%zu bytes)", w->len);
        return -1;
    }
    uint8_t length[2] = {(uint8_t)(w->len & 0xff), (uint8_t)(w->len >> 8)};
    if (send_all(s, length, 2) < 0) return -1;
    return send_all(s, w->data, w->len);
}

/* One network message in a reliable frame of its own. */
static int send_network(zw_session *s, const writer *message) {
    static writer w; /* 64 KiB: off the stack */
    w.len = 0;
    w.overflow = 0;
    w_u8(&w, T_FRAME | FLAG_R);
    w_zint(&w, s->next_sn);
    s->next_sn = (s->next_sn + 1) & s->sn_mask;
    w_raw(&w, message->data, message->len);
    return send_batch(s, &w);
}

/* Reads until a whole batch is in s->batch: 1, its length in *len; 0 nothing within timeout_ms; -1 gone. */
static int read_batch(zw_session *s, int timeout_ms, size_t *len) {
    int64_t deadline = now_ms() + timeout_ms;
    for (;;) {
        if (s->rx_len >= 2) {
            size_t need = (size_t)s->rx[0] | ((size_t)s->rx[1] << 8);
            if (s->rx_len >= 2 + need) {
                memcpy(s->batch, s->rx + 2, need);
                memmove(s->rx, s->rx + 2 + need, s->rx_len - 2 - need);
                s->rx_len -= 2 + need;
                *len = need;
                return 1;
            }
        }
        int64_t left = deadline - now_ms();
        if (left < 0) left = 0;
        int64_t quiet = KEEP_ALIVE_MS - (now_ms() - s->last_sent_ms);
        if (quiet <= 0) { /* we said nothing for a while: tell the twin we are alive */
            const uint8_t keep_alive[] = {1, 0, T_KEEP_ALIVE}; /* a batch of one byte */
            if (send_all(s, keep_alive, sizeof keep_alive) < 0) return -1;
            quiet = KEEP_ALIVE_MS;
        }
        struct pollfd p = {.fd = s->fd, .events = POLLIN};
        int ready = poll(&p, 1, (int)(left < quiet ? left : quiet));
        if (ready < 0 && errno != EINTR) {
            fail(s, "poll: %s", strerror(errno));
            return -1;
        }
        if (ready > 0) {
            ssize_t got = recv(s->fd, s->rx + s->rx_len, 2 * (BATCH_MAX + 2) - s->rx_len, 0);
            if (got == 0) {
                fail(s, "the twin closed the connection");
                return -1;
            }
            if (got < 0 && errno != EINTR && errno != EAGAIN) {
                fail(s, "the connection to the twin broke: %s", strerror(errno));
                return -1;
            }
            if (got > 0) s->rx_len += (size_t)got;
            continue;
        }
        if (now_ms() >= deadline) return 0;
    }
}

/* ---- opening ---- */

static int connect_tcp(zw_session *s, const char *endpoint) {
    if (strncmp(endpoint, "tcp/", 4) != 0) {
        fail(s, "endpoint %s: this client speaks tcp/ only", endpoint);
        return -1;
    }
    char host[256];
    const char *address = endpoint + 4, *colon = strrchr(address, ':');
    if (!colon || colon == address || (size_t)(colon - address) >= sizeof host || !colon[1]) {
        fail(s, "endpoint %s is not tcp/HOST:PORT", endpoint);
        return -1;
    }
    const char *start = address;
    size_t hostlen = (size_t)(colon - address);
    if (*start == '[' && colon[-1] == ']') { /* tcp/[::1]:7447 */
        start++;
        hostlen -= 2;
    }
    memcpy(host, start, hostlen);
    host[hostlen] = '\0';
    struct addrinfo hints = {.ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM, .ai_flags = AI_NUMERICSERV};
    struct addrinfo *found = NULL;
    int rc = getaddrinfo(host, colon + 1, &hints, &found);
    if (rc != 0) {
        fail(s, "endpoint %s: %s", endpoint, gai_strerror(rc));
        return -1;
    }
    int fd = -1, why = 0;
    for (struct addrinfo *a = found; a && fd < 0; a = a->ai_next) {
        fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
        if (fd >= 0 && connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
            why = errno;
            close(fd);
            fd = -1;
        }
    }
    freeaddrinfo(found);
    if (fd < 0) {
        fail(s, "cannot connect to %s: %s", endpoint, strerror(why));
        return -1;
    }
    int one = 1; /* every step is one small message each way: do not let Nagle hold it back */
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    s->fd = fd;
    return 0;
}

/* The next handshake message, which must be an ack of kind MID (INIT or OPEN): 0, or -1 with the reason. */
static int expect(zw_session *s, int timeout_ms, reader *r, uint8_t *header, uint8_t mid, const char *what) {
    size_t len = 0;
    int got = read_batch(s, timeout_ms, &len);
    if (got == 0) fail(s, "no %s from the twin within %d ms", what, timeout_ms);
    if (got <= 0) return -1;
    *r = (reader){.p = s->batch, .len = len};
    *header = r_u8(r);
    if ((*header & 0x1f) == T_CLOSE)
        fail(s, "the twin refused the session (close reason %u): wrong or missing credentials?", r_u8(r));
    else if ((*header & 0x1f) != mid || !(*header & FLAG_A))
        fail(s, "the twin answered the handshake with message 0x%02x, not %s", *header, what);
    else return 0;
    return -1;
}

int zw_open(zw_session *s, const char *endpoint, const char *user, const char *password, int timeout_ms) {
    memset(s, 0, sizeof *s);
    s->fd = -1;
    s->rx = malloc(2 * (BATCH_MAX + 2));
    s->batch = malloc(BATCH_MAX);
    writer *w = calloc(1, sizeof *w);
    if (!s->rx || !s->batch || !w) {
        free(w);
        fail(s, "out of memory");
        return -1;
    }
    s->sn_mask = SN_MASKS[2]; /* the default resolution (u32), unless the twin's InitAck says otherwise */
    s->batch_size = BATCH_MAX;
    random_bytes(s->zid, sizeof s->zid);
    s->zid[15] |= 1; /* a zid's length is up to its last non-zero byte: keep all 16 */
    int auth = user && password;
    int rc = -1;
    if (connect_tcp(s, endpoint) < 0) goto out;

    /* InitSyn: who we are, and (Auth: UsrPwd, unit) that we will authenticate with a user and password */
    w_u8(w, T_INIT | (auth ? FLAG_Z : 0));
    w_u8(w, PROTOCOL_VERSION);
    w_u8(w, WHATAMI_CLIENT | (uint8_t)((sizeof s->zid - 1) << 4));
    w_raw(w, s->zid, sizeof s->zid);
    if (auth) {
        const uint8_t usrpwd_init[] = {EXT_USRPWD | EXT_UNIT};
        w_u8(w, EXT_AUTH | EXT_ZBUF);
        w_bytes(w, usrpwd_init, sizeof usrpwd_init);
    }
    if (send_batch(s, w) < 0) goto out;

    /* InitAck: the sizes it takes, a cookie to give back, and the nonce the password is proven with */
    reader r;
    uint8_t h;
    if (expect(s, timeout_ms, &r, &h, T_INIT, "InitAck") < 0) goto out;
    uint8_t version = r_u8(&r), about = r_u8(&r);
    r.pos += (size_t)(about >> 4) + 1; /* its zid */
    if (version != PROTOCOL_VERSION) {
        fail(s, "the twin speaks Zenoh protocol 0x%02x, this client 0x%02x", version, PROTOCOL_VERSION);
        goto out;
    }
    if (h & FLAG_S) {
        uint8_t resolution = r_u8(&r);
        s->sn_mask = SN_MASKS[resolution & 0x03];
        uint8_t lo = r_u8(&r), hi = r_u8(&r);
        s->batch_size = (uint16_t)(lo | (hi << 8));
    }
    size_t cookie_len;
    const uint8_t *cookie = r_bytes(&r, &cookie_len);
    uint64_t nonce = 0;
    int have_nonce = 0;
    for (int more = (h & FLAG_Z) != 0; more && !r.bad;) {
        uint8_t eh = r_u8(&r);
        more = eh & 0x80;
        size_t n = 0;
        if ((eh & 0x60) == EXT_ZINT) r_zint(&r);
        else if ((eh & 0x60) == EXT_ZBUF) {
            const uint8_t *body = r_bytes(&r, &n);
            if ((eh & 0x0f) != EXT_AUTH || !body) continue;
            reader inner = {.p = body, .len = n};
            for (int more_inner = n > 0; more_inner && !inner.bad;) {
                uint8_t ih = r_u8(&inner);
                more_inner = ih & 0x80;
                if ((ih & 0x60) == EXT_ZINT) {
                    uint64_t v = r_zint(&inner);
                    if ((ih & 0x0f) == EXT_USRPWD) {
                        nonce = v;
                        have_nonce = 1;
                    }
                } else if ((ih & 0x60) == EXT_ZBUF) r_bytes(&inner, &n);
            }
        }
    }
    if (r.bad || !cookie) {
        fail(s, "the twin's InitAck is malformed");
        goto out;
    }
    if (auth && !have_nonce) auth = 0; /* the listener asks for no password: say none */

    /* OpenSyn: our lease, our first sequence number, the cookie, and (UsrPwd) the user and an
     * HMAC-SHA3-256 of the password keyed by the nonce's 8 little-endian bytes */
    uint64_t initial_sn;
    random_bytes((uint8_t *)&initial_sn, sizeof initial_sn);
    initial_sn &= s->sn_mask;
    s->next_sn = initial_sn;
    w->len = 0;
    w_u8(w, T_OPEN | FLAG_T | (auth ? FLAG_Z : 0));
    w_zint(w, LEASE_S);
    w_zint(w, initial_sn);
    w_bytes(w, cookie, cookie_len);
    if (auth) {
        uint8_t key[8], mac[SHA3_256_BYTES];
        for (int i = 0; i < 8; i++) key[i] = (uint8_t)(nonce >> (8 * i));
        hmac_sha3_256(key, sizeof key, (const uint8_t *)password, strlen(password), mac);
        writer *proof = calloc(1, sizeof *proof), *list = calloc(1, sizeof *list);
        if (!proof || !list) {
            free(proof);
            free(list);
            fail(s, "out of memory");
            goto out;
        }
        w_bytes(proof, user, strlen(user));
        w_bytes(proof, mac, sizeof mac);
        w_u8(list, EXT_USRPWD | EXT_ZBUF);
        w_bytes(list, proof->data, proof->len);
        w_u8(w, EXT_AUTH | EXT_ZBUF);
        w_bytes(w, list->data, list->len);
        free(proof);
        free(list);
    }
    if (send_batch(s, w) < 0) goto out;
    if (expect(s, timeout_ms, &r, &h, T_OPEN, "OpenAck") < 0) goto out;
    rc = 0;
out:
    free(w);
    if (rc < 0 && s->fd >= 0) {
        close(s->fd);
        s->fd = -1;
    }
    return rc;
}

/* ---- declarations and replies ---- */

static int declare(zw_session *s, uint8_t kind, uint32_t id, const char *key) {
    writer *w = calloc(1, sizeof *w);
    if (!w) {
        fail(s, "out of memory");
        return -1;
    }
    w_u8(w, N_DECLARE);
    w_u8(w, kind | (key ? FLAG_N : 0));
    w_zint(w, id);
    if (key) {
        w_zint(w, 0); /* no numeric scope: the whole key as text */
        w_bytes(w, key, strlen(key));
    }
    int rc = send_network(s, w);
    free(w);
    return rc;
}

int zw_declare_queryable(zw_session *s, uint32_t id, const char *key) { return declare(s, D_QUERYABLE, id, key); }
int zw_declare_token(zw_session *s, uint32_t id, const char *key) { return declare(s, D_TOKEN, id, key); }
int zw_undeclare_token(zw_session *s, uint32_t id) { return declare(s, D_UNTOKEN, id, NULL); }

static int respond(zw_session *s, uint64_t id, const char *key, uint8_t body, const char *json, size_t len) {
    writer *w = calloc(1, sizeof *w);
    if (!w) {
        fail(s, "out of memory");
        return -1;
    }
    w_u8(w, N_RESPONSE | FLAG_N);
    w_zint(w, id);
    w_zint(w, 0);
    w_bytes(w, key, strlen(key));
    if (body == Z_REPLY) {
        w_u8(w, Z_REPLY);
        w_u8(w, Z_PUT | 0x40); /* E: an encoding follows */
    } else {
        w_u8(w, Z_ERR | 0x40);
    }
    w_zint(w, ENCODING_APPLICATION_JSON << 1); /* the low bit: no schema */
    w_bytes(w, json, len);
    int rc = send_network(s, w);
    free(w);
    return rc;
}

int zw_reply(zw_session *s, uint64_t id, const char *key, const char *json, size_t len) {
    return respond(s, id, key, Z_REPLY, json, len);
}

int zw_reply_err(zw_session *s, uint64_t id, const char *json, size_t len) {
    return respond(s, id, "", Z_ERR, json, len);
}

int zw_final(zw_session *s, uint64_t id) {
    writer *w = calloc(1, sizeof *w);
    if (!w) {
        fail(s, "out of memory");
        return -1;
    }
    w_u8(w, N_RESPONSE_FINAL);
    w_zint(w, id);
    int rc = send_network(s, w);
    free(w);
    return rc;
}

/* ---- reading ---- */

static const char *keyexpr_of(zw_session *s, uint64_t id) {
    for (zw_keyexpr *k = s->keyexprs; k; k = k->next)
        if (k->id == id) return k->key;
    return NULL;
}

/* A key expression on the wire: a numeric scope (0: none, else an id the sender declared when M is set),
 * then with N its text suffix. Resolved into out; 0, or -1 if it names what we do not know. */
static int r_keyexpr(zw_session *s, reader *r, uint8_t header, char *out, size_t size) {
    uint64_t scope = r_zint(r);
    size_t n = 0;
    const uint8_t *suffix = (header & FLAG_N) ? r_bytes(r, &n) : NULL;
    const char *prefix = "";
    if (scope != 0) {
        prefix = (header & FLAG_M) ? keyexpr_of(s, scope) : NULL; /* we declare no ids of our own */
        if (!prefix) return -1;
    }
    if (r->bad || strlen(prefix) + n >= size) return -1;
    snprintf(out, size, "%s%.*s", prefix, (int)n, suffix ? (const char *)suffix : "");
    return 0;
}

static void skip_put_or_del(reader *r) {
    uint8_t h = r_u8(r);
    size_t n;
    if (h & 0x20) { /* T: a timestamp, its time and its zid */
        r_zint(r);
        r->pos += r_u8(r);
    }
    if ((h & 0x1f) == Z_PUT && (h & 0x40)) { /* E: an encoding, maybe with a schema */
        if (r_zint(r) & 1) r_bytes(r, &n);
    }
    if (h & FLAG_Z) r_skip_exts(r);
    if ((h & 0x1f) == Z_PUT) r_bytes(r, &n);
}

/* One network message at r: 1 a query for us (in q), 0 anything else (handled), -1 unreadable. */
static int network_message(zw_session *s, reader *r, zw_query *q) {
    uint8_t h = r_u8(r);
    char key[ZW_KEY_MAX];
    size_t n;
    switch (h & 0x1f) {
    case N_REQUEST: {
        q->id = r_zint(r);
        int known = r_keyexpr(s, r, h, q->key, sizeof q->key);
        if (h & FLAG_Z) r_skip_exts(r);
        uint8_t body = r_u8(r);
        if ((body & 0x1f) != Z_QUERY) {
            r->pos = r->len; /* a put or delete sent as a request: not ours to serve */
            return r->bad ? -1 : 0;
        }
        if (body & 0x20) r_u8(r);         /* C: consolidation */
        if (body & 0x40) r_bytes(r, &n);  /* P: parameters */
        q->payload = NULL;
        q->payload_len = 0;
        for (int more = (body & FLAG_Z) != 0; more && !r->bad;) {
            uint8_t eh = r_u8(r);
            more = eh & 0x80;
            if ((eh & 0x60) == EXT_ZINT) r_zint(r);
            else if ((eh & 0x60) == EXT_ZBUF) {
                const uint8_t *ext = r_bytes(r, &n);
                if ((eh & 0x0f) == EXT_QUERY_BODY && ext) { /* an encoding, then the payload to its end */
                    reader value = {.p = ext, .len = n};
                    if (r_zint(&value) & 1) r_bytes(&value, &n);
                    q->payload = value.p + value.pos;
                    q->payload_len = value.len - value.pos;
                    if (value.bad) r->bad = 1;
                }
            }
        }
        if (r->bad) return -1;
        if (known < 0) { /* a key we cannot read is a query we cannot serve: end it at once */
            zw_final(s, q->id);
            return 0;
        }
        return 1;
    }
    case N_DECLARE: {
        if (h & 0x20) r_zint(r); /* I: the interest it answers */
        if (h & FLAG_Z) r_skip_exts(r);
        uint8_t d = r_u8(r);
        uint64_t id = 0;
        switch (d & 0x1f) {
        case D_KEYEXPR:
            id = r_zint(r);
            if (r_keyexpr(s, r, (uint8_t)((d & FLAG_N) | FLAG_M), key, sizeof key) == 0 && id != 0) {
                zw_keyexpr *k = malloc(sizeof *k);
                char *copy = strdup(key);
                if (k && copy) {
                    *k = (zw_keyexpr){.id = id, .key = copy, .next = s->keyexprs};
                    s->keyexprs = k;
                } else {
                    free(k);
                    free(copy);
                }
            }
            break;
        case D_FINAL:
            break;
        default: /* a subscriber, queryable, token or their undeclaration: its id and maybe a key */
            id = r_zint(r);
            if ((d & 0x1f) % 2 == 0) r_keyexpr(s, r, d, key, sizeof key);
        }
        if (d & FLAG_Z) r_skip_exts(r);
        return r->bad ? -1 : 0;
    }
    case N_INTEREST: {
        uint64_t id = r_zint(r);
        if (h & 0x60) { /* current or future: a mode byte and maybe a key */
            uint8_t mode = r_u8(r);
            if (mode & 0x10) r_keyexpr(s, r, mode, key, sizeof key);
        }
        if (h & FLAG_Z) r_skip_exts(r);
        if (r->bad) return -1;
        if (h & 0x20) { /* it asks what we have declared now: it all went out already, so we are done */
            writer *w = calloc(1, sizeof *w);
            if (!w) return 0;
            w_u8(w, N_DECLARE | 0x20);
            w_zint(w, id);
            w_u8(w, D_FINAL);
            send_network(s, w);
            free(w);
        }
        return 0;
    }
    case N_PUSH:
        r_keyexpr(s, r, h, key, sizeof key);
        if (h & FLAG_Z) r_skip_exts(r);
        skip_put_or_del(r);
        return r->bad ? -1 : 0;
    case N_RESPONSE: {
        r_zint(r);
        r_keyexpr(s, r, h, key, sizeof key);
        if (h & FLAG_Z) r_skip_exts(r);
        uint8_t body = r_u8(r);
        if ((body & 0x1f) == Z_REPLY) {
            if (body & 0x20) r_u8(r);
            if (body & FLAG_Z) r_skip_exts(r);
            skip_put_or_del(r);
        } else {
            if ((body & 0x40) && (r_zint(r) & 1)) r_bytes(r, &n);
            if (body & FLAG_Z) r_skip_exts(r);
            r_bytes(r, &n);
        }
        return r->bad ? -1 : 0;
    }
    case N_RESPONSE_FINAL:
        r_zint(r);
        if (h & FLAG_Z) r_skip_exts(r);
        return r->bad ? -1 : 0;
    case N_OAM:
        r_zint(r);
        if (h & FLAG_Z) r_skip_exts(r);
        if ((h & 0x60) == EXT_ZINT) r_zint(r);
        else if ((h & 0x60) == EXT_ZBUF) r_bytes(r, &n);
        return r->bad ? -1 : 0;
    default:
        return -1;
    }
}

int zw_next_query(zw_session *s, zw_query *q, int timeout_ms) {
    int64_t deadline = now_ms() + timeout_ms;
    for (;;) {
        while (s->region && s->region_pos < s->region_len) {
            reader r = {.p = s->region, .len = s->region_len, .pos = s->region_pos};
            uint8_t header = s->region[s->region_pos];
            int got = network_message(s, &r, q);
            s->region_pos = got < 0 ? s->region_len : r.pos;
            if (got < 0 && !s->warned) { /* the rest of this batch is lost (its length is unknown); go on */
                fprintf(stderr, "zenoh: skipped a message this client cannot read (header 0x%02x)\n", header);
                s->warned = 1;
            }
            if (got == 1) return 1;
        }
        int64_t left = deadline - now_ms();
        size_t len = 0;
        int got = read_batch(s, left > 0 ? (int)left : 0, &len);
        if (got <= 0) return got;
        s->region = NULL;
        reader r = {.p = s->batch, .len = len};
        while (r.pos < r.len && !r.bad && !s->region) {
            uint8_t h = r_u8(&r);
            size_t n;
            switch (h & 0x1f) {
            case T_FRAME: /* its network messages run to the end of the batch */
                r_zint(&r);
                if (h & FLAG_Z) r_skip_exts(&r);
                s->region = s->batch;
                s->region_len = len;
                s->region_pos = r.pos;
                break;
            case T_FRAGMENT: { /* a piece of one network message; the last one has no M flag */
                r_zint(&r);
                if (h & FLAG_Z) r_skip_exts(&r);
                size_t piece = r.len - r.pos;
                uint8_t *grown = realloc(s->whole, s->whole_len + piece + 1);
                if (!grown) {
                    fail(s, "out of memory");
                    return -1;
                }
                s->whole = grown;
                memcpy(s->whole + s->whole_len, r.p + r.pos, piece);
                s->whole_len += piece;
                r.pos = r.len;
                if (!(h & FLAG_M_FRAGMENT)) {
                    s->region = s->whole;
                    s->region_len = s->whole_len;
                    s->region_pos = 0;
                    s->whole_len = 0; /* the next fragments start anew; region stays valid until then */
                }
                break;
            }
            case T_KEEP_ALIVE:
                if (h & FLAG_Z) r_skip_exts(&r);
                break;
            case T_CLOSE:
                fail(s, "the twin closed the session (reason %u)", r_u8(&r));
                return -1;
            case T_OAM:
                r_zint(&r);
                if (h & FLAG_Z) r_skip_exts(&r);
                if ((h & 0x60) == EXT_ZINT) r_zint(&r);
                else if ((h & 0x60) == EXT_ZBUF) r_bytes(&r, &n);
                break;
            default:
                r.pos = r.len; /* nothing else comes once a session is open */
            }
        }
    }
}

void zw_close(zw_session *s) {
    if (s->fd >= 0) {
        uint8_t close_message[] = {2, 0, T_CLOSE | 0x20, 0}; /* S: the whole session; reason generic */
        send_all(s, close_message, sizeof close_message);
        close(s->fd);
        s->fd = -1;
    }
    while (s->keyexprs) {
        zw_keyexpr *next = s->keyexprs->next;
        free(s->keyexprs->key);
        free(s->keyexprs);
        s->keyexprs = next;
    }
    free(s->rx);
    free(s->batch);
    free(s->whole);
    s->rx = s->batch = s->whole = NULL;
}
