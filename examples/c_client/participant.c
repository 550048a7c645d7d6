/* See participant.h. */
#define _POSIX_C_SOURCE 200809L
#include "participant.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "zenoh_wire.h"

#define VERSION 1                 /* the protocol version this client speaks */
#define IDLE_LIMIT_MS 30000       /* no query this long: the twin is gone */
#define OPEN_TIMEOUT_MS 5000
#define REJOIN_LIMIT_S 30         /* a lost session is opened again for this long before giving up */
#define BATCH_QUERIES 64          /* queries taken in one go, so that only the newest step is answered */
#define CONFIG_MAX (1 << 20)

typedef struct {
    uint64_t id;
    char key[ZW_KEY_MAX];
    char *payload; /* a copy, NUL-terminated */
    size_t len;
} query;

typedef struct {
    const policy *policy;
    const char *name;       /* the program's, for its error lines */
    zw_session zenoh;
    int open;
    const json *endpoints;  /* from the configuration */
    const char *user, *password;
    char queryable[ZW_KEY_MAX], token[ZW_KEY_MAX];
    char *run;              /* the run we were initialised for; NULL before init */
    long steps;
    int done;
} client;

int name_index(const json *config, const char *key, const char *name) {
    const json *names = json_get(config, key);
    if (!names || names->type != JSON_ARRAY) return -1;
    for (size_t i = 0; i < names->count; i++)
        if (names->items[i].type == JSON_STRING && strcmp(names->items[i].string, name) == 0) return (int)i;
    return -1;
}

static const char *op_of(const char *key) {
    const char *slash = strrchr(key, '/');
    return slash ? slash + 1 : key;
}

/* An error reply: the master ends the run and prints its message. */
static int refuse(client *c, const query *q, const char *fmt, const char *detail) {
    char message[512];
    snprintf(message, sizeof message, fmt, detail);
    json_out out = {0};
    json_out_raw(&out, "{\"v\":1,\"type\":\"error\",\"run\":");
    if (c->run) json_out_string(&out, c->run);
    else json_out_raw(&out, "null");
    json_out_raw(&out, ",\"message\":");
    json_out_string(&out, message);
    json_out_raw(&out, "}");
    int rc = out.failed ? -1 : zw_reply_err(&c->zenoh, q->id, out.data, out.len);
    json_out_free(&out);
    return rc;
}

/* {"v":1,"type":TYPE,"run":RUN,<middle>BODY} as the reply to q */
static int reply(client *c, const query *q, const char *type, const char *middle, const char *body) {
    json_out out = {0};
    json_out_raw(&out, "{\"v\":1,\"type\":");
    json_out_string(&out, type);
    json_out_raw(&out, ",\"run\":");
    json_out_string(&out, c->run);
    json_out_raw(&out, middle);
    json_out_raw(&out, body);
    json_out_raw(&out, "}");
    int rc = out.failed ? refuse(c, q, "%s: cannot write the reply", op_of(q->key))
                        : zw_reply(&c->zenoh, q->id, q->key, out.data, out.len);
    json_out_free(&out);
    return rc;
}

static int serve_step(client *c, const query *q, const json *m) {
    const json *inputs = json_get(m, "inputs"), *tick = json_get(m, "tick");
    const json *obs = json_get(inputs, "observation");
    size_t size = c->policy->observation_size;
    int ok = obs && obs->type == JSON_ARRAY && obs->count >= size && tick && tick->type == JSON_NUMBER &&
             tick->number >= 0 && tick->number < 9e15 && tick->number == floor(tick->number);
    if (!ok) return refuse(c, q, "step: needs a tick and inputs with an observation of %s numbers",
                           c->policy->scenario);
    double *observation = malloc(size * sizeof *observation);
    if (!observation) return refuse(c, q, "step: %s", "out of memory");
    for (size_t i = 0; ok && i < size; i++) observation[i] = json_number_at(obs, i, &ok);
    char why[256] = "";
    json_out outputs = {0};
    int rc;
    if (!ok) rc = refuse(c, q, "step: the observation is not all numbers%s", "");
    else if (c->policy->step(observation, inputs, &outputs, why, sizeof why) < 0 || outputs.failed)
        rc = refuse(c, q, "step: %s", why[0] ? why : "no decision");
    else {
        char middle[64];
        snprintf(middle, sizeof middle, ",\"tick\":%.0f,\"outputs\":", tick->number + 1);
        rc = reply(c, q, "outputs", middle, outputs.data);
        c->steps++;
    }
    json_out_free(&outputs);
    free(observation);
    return rc;
}

/* Answers one query (a reply, an error reply, or nothing for another run's); the caller ends it. */
static int serve(client *c, const query *q) {
    const char *op = op_of(q->key);
    char why[256];
    json *m = json_parse(q->payload, q->len, why, sizeof why);
    if (!m || m->type != JSON_OBJECT) {
        json_free(m);
        return refuse(c, q, "%s: not a JSON object", op);
    }
    const json *v = json_get(m, "v"), *run = json_get(m, "run");
    int rc = 0;
    if (!v || v->type != JSON_NUMBER || v->number != VERSION) {
        rc = refuse(c, q, "%s: this client speaks protocol version 1 only", op);
    } else if (strcmp(op, "init") == 0) {
        const json *config = json_get(json_get(m, "spec"), "config"), *scenario = json_get(config, "scenario");
        why[0] = '\0';
        if (!run || run->type != JSON_STRING) rc = refuse(c, q, "%s: no run", op);
        else if (!scenario || scenario->type != JSON_STRING || strcmp(scenario->string, c->policy->scenario) != 0)
            rc = refuse(c, q, "init: this client plays another scenario than %s",
                        scenario && scenario->type == JSON_STRING ? scenario->string : "(none)");
        else if (c->policy->init(config, why, sizeof why) < 0) rc = refuse(c, q, "init: %s", why);
        else {
            free(c->run);
            c->run = strdup(run->string);
            rc = c->run ? reply(c, q, "outputs", ",\"tick\":0,\"outputs\":", "{}") : -1;
        }
    } else if (!c->run || !run || run->type != JSON_STRING || strcmp(run->string, c->run) != 0) {
        rc = 0; /* another run's query (or one before init): we serve only ours, and say nothing */
    } else if (strcmp(op, "step") == 0) {
        rc = serve_step(c, q, m);
    } else if (strcmp(op, "terminate") == 0) {
        char report[64];
        snprintf(report, sizeof report, "{\"steps\":%ld}", c->steps);
        rc = reply(c, q, "report", ",\"report\":", report);
        c->done = 1;
    }
    json_free(m);
    return rc;
}

/* Opens a session at the first endpoint that takes us and declares the queryable and the token. */
static int join(client *c) {
    for (size_t i = 0; i < c->endpoints->count; i++) {
        if (c->endpoints->items[i].type != JSON_STRING) continue;
        if (zw_open(&c->zenoh, c->endpoints->items[i].string, c->user, c->password, OPEN_TIMEOUT_MS) == 0 &&
            zw_declare_queryable(&c->zenoh, 1, c->queryable) == 0 && zw_declare_token(&c->zenoh, 2, c->token) == 0) {
            c->open = 1;
            return 0;
        }
        zw_close(&c->zenoh);
    }
    return -1;
}

static int rejoin(client *c) {
    struct timespec pause = {0, 500000000};
    fprintf(stderr, "%s: %s; joining again\n", c->name, c->zenoh.error);
    zw_close(&c->zenoh);
    c->open = 0;
    for (int tries = 2 * REJOIN_LIMIT_S; tries > 0; tries--) {
        if (join(c) == 0) return 0;
        nanosleep(&pause, NULL);
    }
    return -1;
}

/* Takes the queries that are here (waiting up to timeout_ms for the first) into batch; how many, or -1. */
static int take(client *c, query *batch, int timeout_ms) {
    int n = 0;
    zw_query got;
    int rc = zw_next_query(&c->zenoh, &got, timeout_ms);
    while (rc == 1) {
        query *q = &batch[n];
        q->payload = malloc(got.payload_len + 1);
        if (!q->payload) break;
        q->id = got.id;
        memcpy(q->key, got.key, sizeof q->key);
        if (got.payload_len) memcpy(q->payload, got.payload, got.payload_len);
        q->payload[got.payload_len] = '\0';
        q->len = got.payload_len;
        if (++n == BATCH_QUERIES) break;
        rc = zw_next_query(&c->zenoh, &got, 0);
    }
    return rc < 0 && n == 0 ? -1 : n;
}

static int serve_all(client *c) {
    static query batch[BATCH_QUERIES];
    int64_t idle_ms = 0;
    while (!c->done) {
        int n = take(c, batch, 1000);
        if (n < 0) {
            if (rejoin(c) < 0) {
                fprintf(stderr, "%s: cannot join the twin again: %s\n", c->name, c->zenoh.error);
                return 1;
            }
            continue;
        }
        if (n == 0) {
            if ((idle_ms += 1000) >= IDLE_LIMIT_MS) {
                fprintf(stderr, "%s: no query for %d s; is the twin running?\n", c->name, IDLE_LIMIT_MS / 1000);
                return 1;
            }
            continue;
        }
        idle_ms = 0;
        /* Of several steps here at once only the newest is answered: the master has given up on the others
         * (docs/protocol.md, "A step is lockstep"). Every query is ended, answered or not. */
        int newest = -1, failed = 0;
        for (int i = 0; i < n; i++)
            if (strcmp(op_of(batch[i].key), "step") == 0) newest = i;
        for (int i = 0; i < n; i++) {
            int is_step = strcmp(op_of(batch[i].key), "step") == 0;
            if (!failed && !c->done && (!is_step || i == newest) && serve(c, &batch[i]) < 0) failed = 1;
            if (!failed && zw_final(&c->zenoh, batch[i].id) < 0) failed = 1;
            free(batch[i].payload);
        }
        if (failed && !c->done && rejoin(c) < 0) {
            fprintf(stderr, "%s: cannot join the twin again: %s\n", c->name, c->zenoh.error);
            return 1;
        }
    }
    printf("episode over after %ld decisions\n", c->steps);
    zw_undeclare_token(&c->zenoh, 2);
    return 0;
}

static char *read_config(const char *name, const char *path, double wait_s, size_t *len) {
    FILE *f = NULL;
    struct timespec pause = {0, 100000000};
    /* the twin writes the file only once it listens: a client started beside it waits a little */
    for (long tries = (long)(wait_s * 10); !(f = fopen(path, "rb")) && errno == ENOENT && tries > 0; tries--)
        nanosleep(&pause, NULL);
    if (!f) {
        fprintf(stderr, "%s: cannot read the Zenoh client configuration %s: %s\n", name, path, strerror(errno));
        return NULL;
    }
    char *text = malloc(CONFIG_MAX);
    errno = 0;
    size_t n = text ? fread(text, 1, CONFIG_MAX, f) : 0;
    int failed = !text || ferror(f) || n == CONFIG_MAX;
    int why = errno;
    fclose(f);
    if (failed) {
        fprintf(stderr, "%s: cannot read the Zenoh client configuration %s: %s\n", name, path,
                why ? strerror(why) : "too large");
        free(text);
        return NULL;
    }
    *len = n;
    return text;
}

static int usage(const char *name, int code) {
    fprintf(stderr, "usage: %s [--twin-id ID] [--wait SECONDS] [CONFIG]\n", name);
    return code;
}

int participant_main(int argc, char **argv, const policy *p) {
    const char *name = strrchr(argv[0], '/') ? strrchr(argv[0], '/') + 1 : argv[0];
    const char *path = NULL, *twin_id = "0";
    double wait_s = 30;
    for (int i = 1; i < argc; i++) {
        char *end = NULL;
        if (strcmp(argv[i], "--twin-id") == 0 && i + 1 < argc) twin_id = argv[++i];
        else if (strcmp(argv[i], "--wait") == 0 && i + 1 < argc) {
            wait_s = strtod(argv[++i], &end);
            if (*end || !(wait_s >= 0 && wait_s <= 3600)) return usage(name, 2);
        } else if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) return usage(name, 0);
        else if (argv[i][0] == '-' || path) return usage(name, 2);
        else path = argv[i];
    }
    if (strlen(twin_id) > 64 || strpbrk(twin_id, "/*$?#") || !*twin_id) return usage(name, 2);
    char default_path[4096];
    if (!path) path = getenv("TWIN_CLIENT_CONFIG"); /* as `twin protocol check` sets it */
    if (!path || !*path) { /* where twin writes it: $TWIN_CACHE_DIR, else $XDG_CACHE_HOME/twin, else ~/.cache/twin */
        const char *cache = getenv("TWIN_CACHE_DIR"), *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
        if (cache && *cache) snprintf(default_path, sizeof default_path, "%s/twins/%s/zenoh-client.json5", cache,
                                      twin_id);
        else if (xdg && *xdg) snprintf(default_path, sizeof default_path, "%s/twin/twins/%s/zenoh-client.json5",
                                       xdg, twin_id);
        else snprintf(default_path, sizeof default_path, "%s/.cache/twin/twins/%s/zenoh-client.json5",
                      home ? home : ".", twin_id);
        path = default_path;
    }

    size_t len = 0;
    char *text = read_config(name, path, wait_s, &len), why[160] = "";
    if (!text) return 1;
    /* twin writes its client configuration as JSON (a subset of JSON5); a hand-written JSON5 file with
     * comments or unquoted keys is not read here */
    json *config = json_parse(text, len, why, sizeof why);
    free(text);
    const json *endpoints = json_get(json_get(config, "connect"), "endpoints");
    const json *usrpwd = json_get(json_get(json_get(config, "transport"), "auth"), "usrpwd");
    const json *user = json_get(usrpwd, "user"), *password = json_get(usrpwd, "password");
    if (!config || !endpoints || endpoints->type != JSON_ARRAY || endpoints->count == 0 ||
        (usrpwd && (!user || user->type != JSON_STRING || !password || password->type != JSON_STRING))) {
        fprintf(stderr, "%s: %s is not a Zenoh client configuration written by twin (%s)\n", name, path,
                config ? "it needs connect.endpoints, and a user and a password in transport.auth.usrpwd" : why);
        json_free(config);
        return 1;
    }

    client c = {.policy = p, .name = name, .endpoints = endpoints, .user = usrpwd ? user->string : NULL,
                .password = usrpwd ? password->string : NULL};
    c.zenoh.fd = -1; /* nothing open yet */
    snprintf(c.queryable, sizeof c.queryable, "twin/%s/participant/policy/*", twin_id);
    snprintf(c.token, sizeof c.token, "twin/%s/participant/policy/alive", twin_id);
    int status;
    if (join(&c) < 0) {
        fprintf(stderr, "%s: %s\n", name, c.zenoh.error[0] ? c.zenoh.error : "no endpoint to connect to");
        status = 1;
    } else {
        status = serve_all(&c);
    }
    zw_close(&c.zenoh);
    json_free(config);
    free(c.run);
    return status;
}
