/* See json.h. */
#include "json.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_DEPTH 64 /* nesting beyond this is refused, so a hostile message cannot exhaust the stack */

typedef struct {
    const char *p, *end, *start;
    char *err;
    size_t err_size;
    int depth;
} parser;

static int bad(parser *ps, const char *what) {
    if (ps->err && ps->err_size && !ps->err[0])
        snprintf(ps->err, ps->err_size, "%s at byte %zu", what, (size_t)(ps->p - ps->start));
    return -1;
}

static void skip_space(parser *ps) {
    while (ps->p < ps->end && (*ps->p == ' ' || *ps->p == '\t' || *ps->p == '\n' || *ps->p == '\r')) ps->p++;
}

static int literal(parser *ps, const char *word) {
    size_t n = strlen(word);
    if ((size_t)(ps->end - ps->p) < n || memcmp(ps->p, word, n) != 0) return bad(ps, "not JSON");
    ps->p += n;
    return 0;
}

static int hex4(parser *ps, unsigned *out) {
    *out = 0;
    for (int i = 0; i < 4; i++, ps->p++) {
        if (ps->p >= ps->end) return bad(ps, "a cut \\u escape");
        char c = *ps->p;
        unsigned d = c >= '0' && c <= '9' ? (unsigned)(c - '0') : c >= 'a' && c <= 'f' ? (unsigned)(c - 'a' + 10)
                   : c >= 'A' && c <= 'F' ? (unsigned)(c - 'A' + 10) : 16u;
        if (d > 15) return bad(ps, "a bad \\u escape");
        *out = *out * 16 + d;
    }
    return 0;
}

static int parse_string(parser *ps, char **out) {
    ps->p++; /* the opening quote */
    size_t cap = 16, len = 0;
    char *s = malloc(cap);
    if (!s) return bad(ps, "out of memory");
    for (;;) {
        if (ps->p >= ps->end) {
            free(s);
            return bad(ps, "an unterminated string");
        }
        unsigned char c = (unsigned char)*ps->p++;
        unsigned code = c;
        int raw = 1;
        if (c == '"') break;
        if (c < 0x20) {
            free(s);
            return bad(ps, "a control character in a string");
        }
        if (c == '\\') {
            raw = 0;
            char e = ps->p < ps->end ? *ps->p++ : '\0';
            switch (e) {
            case '"': code = '"'; break;
            case '\\': code = '\\'; break;
            case '/': code = '/'; break;
            case 'b': code = '\b'; break;
            case 'f': code = '\f'; break;
            case 'n': code = '\n'; break;
            case 'r': code = '\r'; break;
            case 't': code = '\t'; break;
            case 'u':
                if (hex4(ps, &code) < 0) {
                    free(s);
                    return -1;
                }
                if (code >= 0xd800 && code < 0xdc00 && ps->end - ps->p >= 6 && ps->p[0] == '\\' && ps->p[1] == 'u') {
                    unsigned low;
                    ps->p += 2;
                    if (hex4(ps, &low) < 0) {
                        free(s);
                        return -1;
                    }
                    code = low >= 0xdc00 && low < 0xe000 ? 0x10000 + ((code - 0xd800) << 10) + (low - 0xdc00) : 0xfffd;
                } else if (code >= 0xd800 && code < 0xe000) {
                    code = 0xfffd; /* a lone surrogate */
                }
                break;
            default:
                free(s);
                return bad(ps, "a bad escape in a string");
            }
        }
        if (len + 5 > cap) {
            char *grown = realloc(s, cap *= 2);
            if (!grown) {
                free(s);
                return bad(ps, "out of memory");
            }
            s = grown;
        }
        if (raw || code < 0x80) s[len++] = (char)code; /* raw bytes pass through: the text is UTF-8 */
        else if (code < 0x800) {
            s[len++] = (char)(0xc0 | (code >> 6));
            s[len++] = (char)(0x80 | (code & 0x3f));
        } else if (code < 0x10000) {
            s[len++] = (char)(0xe0 | (code >> 12));
            s[len++] = (char)(0x80 | ((code >> 6) & 0x3f));
            s[len++] = (char)(0x80 | (code & 0x3f));
        } else {
            s[len++] = (char)(0xf0 | (code >> 18));
            s[len++] = (char)(0x80 | ((code >> 12) & 0x3f));
            s[len++] = (char)(0x80 | ((code >> 6) & 0x3f));
            s[len++] = (char)(0x80 | (code & 0x3f));
        }
    }
    s[len] = '\0';
    *out = s;
    return 0;
}

static int parse_number(parser *ps, double *out) {
    const char *q = ps->p;
    if (q < ps->end && *q == '-') q++;
    if (q >= ps->end || *q < '0' || *q > '9') return bad(ps, "not JSON");
    if (*q == '0') q++;
    else while (q < ps->end && *q >= '0' && *q <= '9') q++;
    if (q < ps->end && *q == '.') {
        q++;
        if (q >= ps->end || *q < '0' || *q > '9') return bad(ps, "a bad number");
        while (q < ps->end && *q >= '0' && *q <= '9') q++;
    }
    if (q < ps->end && (*q == 'e' || *q == 'E')) {
        q++;
        if (q < ps->end && (*q == '+' || *q == '-')) q++;
        if (q >= ps->end || *q < '0' || *q > '9') return bad(ps, "a bad number");
        while (q < ps->end && *q >= '0' && *q <= '9') q++;
    }
    char buf[64]; /* strtod needs a terminated copy; longer numbers are not the twin's */
    size_t n = (size_t)(q - ps->p);
    if (n >= sizeof buf) return bad(ps, "a number too long");
    memcpy(buf, ps->p, n);
    buf[n] = '\0';
    *out = strtod(buf, NULL);
    if (!isfinite(*out)) return bad(ps, "a number out of range");
    ps->p = q;
    return 0;
}

static int parse_value(parser *ps, json *v);

static int add_item(parser *ps, json *v, char *key) {
    if ((v->count & (v->count - 1)) == 0) { /* grow at powers of two */
        size_t cap = v->count ? v->count * 2 : 4;
        json *items = realloc(v->items, cap * sizeof *items);
        if (items) v->items = items;
        char **keys = v->type == JSON_OBJECT ? realloc(v->keys, cap * sizeof *keys) : NULL;
        if (keys) v->keys = keys;
        if (!items || (v->type == JSON_OBJECT && !keys)) {
            free(key);
            return bad(ps, "out of memory");
        }
    }
    memset(&v->items[v->count], 0, sizeof v->items[0]);
    if (v->type == JSON_OBJECT) v->keys[v->count] = key;
    v->count++;
    return parse_value(ps, &v->items[v->count - 1]);
}

static int parse_value(parser *ps, json *v) {
    skip_space(ps);
    if (ps->p >= ps->end) return bad(ps, "unexpected end of JSON");
    switch (*ps->p) {
    case 'n': v->type = JSON_NULL; return literal(ps, "null");
    case 't': v->type = JSON_BOOL; v->boolean = 1; return literal(ps, "true");
    case 'f': v->type = JSON_BOOL; return literal(ps, "false");
    case '"': v->type = JSON_STRING; return parse_string(ps, &v->string);
    case '[':
    case '{': {
        char close = *ps->p == '[' ? ']' : '}';
        v->type = close == ']' ? JSON_ARRAY : JSON_OBJECT;
        if (++ps->depth > MAX_DEPTH) return bad(ps, "JSON nested too deep");
        ps->p++;
        skip_space(ps);
        if (ps->p < ps->end && *ps->p == close) {
            ps->p++;
            ps->depth--;
            return 0;
        }
        for (;;) {
            char *key = NULL;
            if (v->type == JSON_OBJECT) {
                skip_space(ps);
                if (ps->p >= ps->end || *ps->p != '"') return bad(ps, "an object key is not a string");
                if (parse_string(ps, &key) < 0) return -1;
                skip_space(ps);
                if (ps->p >= ps->end || *ps->p != ':') {
                    free(key);
                    return bad(ps, "no ':' after an object key");
                }
                ps->p++;
            }
            if (add_item(ps, v, key) < 0) return -1;
            skip_space(ps);
            if (ps->p < ps->end && *ps->p == ',') {
                ps->p++;
                continue;
            }
            if (ps->p < ps->end && *ps->p == close) {
                ps->p++;
                ps->depth--;
                return 0;
            }
            return bad(ps, close == ']' ? "no ',' or ']' in an array" : "no ',' or '}' in an object");
        }
    }
    default: v->type = JSON_NUMBER; return parse_number(ps, &v->number);
    }
}

static void clear(json *v) {
    free(v->string);
    for (size_t i = 0; i < v->count; i++) {
        clear(&v->items[i]);
        if (v->keys) free(v->keys[i]);
    }
    free(v->items);
    free(v->keys);
}

void json_free(json *v) {
    if (!v) return;
    clear(v);
    free(v);
}

json *json_parse(const char *text, size_t len, char *err, size_t err_size) {
    parser ps = {.p = text, .end = text + len, .start = text, .err = err, .err_size = err_size};
    if (err && err_size) err[0] = '\0';
    json *v = calloc(1, sizeof *v);
    if (!v) {
        bad(&ps, "out of memory");
        return NULL;
    }
    int rc = parse_value(&ps, v);
    skip_space(&ps);
    if (rc == 0 && ps.p != ps.end) rc = bad(&ps, "text after the JSON value");
    if (rc < 0) {
        json_free(v);
        return NULL;
    }
    return v;
}

const json *json_get(const json *o, const char *key) {
    const json *found = NULL;
    if (o && o->type == JSON_OBJECT)
        for (size_t i = 0; i < o->count; i++)
            if (strcmp(o->keys[i], key) == 0) found = &o->items[i];
    return found;
}

double json_number_at(const json *a, size_t i, int *ok) {
    if (!a || a->type != JSON_ARRAY || i >= a->count || a->items[i].type != JSON_NUMBER) {
        *ok = 0;
        return 0.0;
    }
    return a->items[i].number;
}

static void put(json_out *o, const char *p, size_t n) {
    if (o->failed) return;
    if (o->len + n + 1 > o->cap) {
        size_t cap = o->cap ? o->cap : 256;
        while (o->len + n + 1 > cap) cap *= 2;
        char *grown = realloc(o->data, cap);
        if (!grown) {
            o->failed = 1;
            return;
        }
        o->data = grown;
        o->cap = cap;
    }
    memcpy(o->data + o->len, p, n);
    o->len += n;
    o->data[o->len] = '\0';
}

void json_out_raw(json_out *o, const char *text) { put(o, text, strlen(text)); }

void json_out_string(json_out *o, const char *text) {
    put(o, "\"", 1);
    for (const unsigned char *c = (const unsigned char *)text; *c; c++) {
        char esc[8];
        if (*c == '"' || *c == '\\') {
            esc[0] = '\\';
            esc[1] = (char)*c;
            put(o, esc, 2);
        } else if (*c < 0x20) {
            snprintf(esc, sizeof esc, "\\u%04x", *c);
            put(o, esc, 6);
        } else {
            put(o, (const char *)c, 1);
        }
    }
    put(o, "\"", 1);
}

void json_out_number(json_out *o, double x) {
    if (!isfinite(x)) {
        o->failed = 1; /* JSON has no NaN or infinity, and the twin takes none */
        return;
    }
    char buf[32];
    for (int precision = 1; precision <= 17; precision++) { /* the shortest text that reads back the same */
        snprintf(buf, sizeof buf, "%.*g", precision, x);
        if (strtod(buf, NULL) == x) break;
    }
    put(o, buf, strlen(buf));
}

void json_out_free(json_out *o) {
    free(o->data);
    *o = (json_out){0};
}
