/* A small JSON reader and writer (RFC 8259), enough for the twin's messages and its client configuration:
 * the client uses no library but libc. Numbers are doubles, written in shortest round-trip form as
 * docs/protocol.md asks; NaN and infinity are refused. */
#ifndef TWIN_JSON_H
#define TWIN_JSON_H

#include <stddef.h>

typedef enum { JSON_NULL, JSON_BOOL, JSON_NUMBER, JSON_STRING, JSON_ARRAY, JSON_OBJECT } json_type;

typedef struct json {
    json_type type;
    int boolean;
    double number;
    char *string;        /* JSON_STRING: UTF-8, NUL-terminated (a \u0000 inside ends it early) */
    size_t count;        /* JSON_ARRAY, JSON_OBJECT: how many items */
    struct json *items;  /* their values */
    char **keys;         /* JSON_OBJECT: their keys */
} json;

/* The value in TEXT (LEN bytes), or NULL with a one-line reason in ERR. Free it with json_free. */
json *json_parse(const char *text, size_t len, char *err, size_t err_size);
void json_free(json *value);

/* The member KEY of an object (the last one, if repeated), or NULL. */
const json *json_get(const json *object, const char *key);
/* The number at INDEX of an array, or 0 with *ok cleared when it is missing or not a number. */
double json_number_at(const json *array, size_t index, int *ok);

/* A growing text to write JSON into. */
typedef struct {
    char *data;
    size_t len, cap;
    int failed; /* out of memory, or a number JSON cannot hold */
} json_out;

void json_out_raw(json_out *out, const char *text);
void json_out_string(json_out *out, const char *text);
void json_out_number(json_out *out, double value);
void json_out_free(json_out *out);

#endif
