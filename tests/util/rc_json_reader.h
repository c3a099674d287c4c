/* rc_json_reader.h - a small strict JSON reader for the tests (header-only).
 *
 * Recursive descent over objects, strings, numbers, null, true and false (the
 * subset `railcal sim --json` prints; arrays are refused). Strict: RFC 8259
 * number grammar (no leading zeros, no "1.", no NaN), no unescaped control
 * characters in strings, no trailing commas, no duplicate keys in an object and
 * nothing but whitespace after the value.
 *
 *   rc_jvalue v;
 *   char err[256];
 *   if (rc_json_parse(text, &v, err, sizeof err) != 0) ... err says where and what
 *   const rc_jvalue *t = rc_json_member(&v, "t_engage");
 *   rc_json_free(&v);
 */
#ifndef RC_JSON_READER_H
#define RC_JSON_READER_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* nesting limit of objects */
#define RC_JSON_MAX_DEPTH 64

typedef enum rc_jtype {
  RC_J_NULL,
  RC_J_FALSE,
  RC_J_TRUE,
  RC_J_NUMBER,
  RC_J_STRING,
  RC_J_OBJECT,
  RC_J_ARRAY
} rc_jtype;

/* one parsed value; an object owns its keys and member values */
typedef struct rc_jvalue {
  rc_jtype type;
  double number;             /* RC_J_NUMBER */
  char *string;              /* RC_J_STRING: decoded UTF-8, NUL-terminated */
  int n;                     /* RC_J_OBJECT, RC_J_ARRAY: members, in input order */
  char **keys;               /* RC_J_OBJECT: decoded keys (NULL for an array) */
  struct rc_jvalue *values;  /* RC_J_OBJECT: values[i] belongs to keys[i] */
} rc_jvalue;

typedef struct rc_jparser {
  const char *text; /* start of the input, for offsets in messages */
  const char *p;    /* next character */
  int depth;
  char *err;
  size_t err_size;
} rc_jparser;

static inline void rc_json_free(rc_jvalue *v) {
  if (!v) return;
  free(v->string);
  for (int i = 0; i < v->n; i++) {
    if (v->keys) free(v->keys[i]);
    rc_json_free(&v->values[i]);
  }
  free(v->keys);
  free(v->values);
  memset(v, 0, sizeof *v);
}

/* record the first error with its byte offset; always returns -1 */
static inline int rc_jfail(rc_jparser *P, const char *fmt, ...) {
  if (P->err && P->err_size && !P->err[0]) {
    int w = snprintf(P->err, P->err_size, "at byte %ld: ", (long)(P->p - P->text));
    if (w >= 0 && (size_t)w < P->err_size) {
      va_list ap;
      va_start(ap, fmt);
      vsnprintf(P->err + w, P->err_size - (size_t)w, fmt, ap);
      va_end(ap);
    }
  }
  return -1;
}

static inline void rc_jskip_ws(rc_jparser *P) {
  while (*P->p == ' ' || *P->p == '\t' || *P->p == '\n' || *P->p == '\r') P->p++;
}

static inline int rc_jis_digit(char c) { return c >= '0' && c <= '9'; }

static inline int rc_jhex4(rc_jparser *P, unsigned *out) {
  unsigned v = 0;
  for (int i = 0; i < 4; i++) {
    char c = P->p[i];
    v <<= 4;
    if (c >= '0' && c <= '9')
      v |= (unsigned)(c - '0');
    else if (c >= 'a' && c <= 'f')
      v |= (unsigned)(c - 'a' + 10);
    else if (c >= 'A' && c <= 'F')
      v |= (unsigned)(c - 'A' + 10);
    else
      return rc_jfail(P, "bad \\u escape");
  }
  P->p += 4;
  *out = v;
  return 0;
}

/* append code point cp as UTF-8 to buf (room for 4 more bytes is guaranteed) */
static inline size_t rc_jput_utf8(char *buf, size_t n, unsigned cp) {
  if (cp < 0x80) {
    buf[n++] = (char)cp;
  } else if (cp < 0x800) {
    buf[n++] = (char)(0xC0 | (cp >> 6));
    buf[n++] = (char)(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    buf[n++] = (char)(0xE0 | (cp >> 12));
    buf[n++] = (char)(0x80 | ((cp >> 6) & 0x3F));
    buf[n++] = (char)(0x80 | (cp & 0x3F));
  } else {
    buf[n++] = (char)(0xF0 | (cp >> 18));
    buf[n++] = (char)(0x80 | ((cp >> 12) & 0x3F));
    buf[n++] = (char)(0x80 | ((cp >> 6) & 0x3F));
    buf[n++] = (char)(0x80 | (cp & 0x3F));
  }
  return n;
}

/* a string at P->p (on the opening quote); *out is malloc'd */
static inline int rc_jstring(rc_jparser *P, char **out) {
  const char *start = ++P->p;
  size_t n = 0;
  /* the decoded text is never longer than the raw text that is left */
  char *buf = malloc(strlen(start) + 4);
  if (!buf) return rc_jfail(P, "out of memory");
  for (;;) {
    unsigned char c = (unsigned char)*P->p;
    if (c == '\0') {
      free(buf);
      return rc_jfail(P, "unterminated string");
    }
    if (c == '"') {
      P->p++;
      break;
    }
    if (c < 0x20) {
      free(buf);
      return rc_jfail(P, "unescaped control character 0x%02x in a string", c);
    }
    if (c != '\\') {
      buf[n++] = (char)c;
      P->p++;
      continue;
    }
    P->p++;
    char e = *P->p++;
    switch (e) {
      case '"': buf[n++] = '"'; break;
      case '\\': buf[n++] = '\\'; break;
      case '/': buf[n++] = '/'; break;
      case 'b': buf[n++] = '\b'; break;
      case 'f': buf[n++] = '\f'; break;
      case 'n': buf[n++] = '\n'; break;
      case 'r': buf[n++] = '\r'; break;
      case 't': buf[n++] = '\t'; break;
      case 'u': {
        unsigned cp = 0, lo = 0;
        if (rc_jhex4(P, &cp) != 0) {
          free(buf);
          return -1;
        }
        if (cp >= 0xDC00 && cp <= 0xDFFF) {
          free(buf);
          return rc_jfail(P, "lone low surrogate \\u%04x", cp);
        }
        if (cp >= 0xD800 && cp <= 0xDBFF) {
          if (P->p[0] != '\\' || P->p[1] != 'u') {
            free(buf);
            return rc_jfail(P, "high surrogate without its low half");
          }
          P->p += 2;
          if (rc_jhex4(P, &lo) != 0) {
            free(buf);
            return -1;
          }
          if (lo < 0xDC00 || lo > 0xDFFF) {
            free(buf);
            return rc_jfail(P, "high surrogate without its low half");
          }
          cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
        }
        if (cp == 0) {
          free(buf);
          return rc_jfail(P, "\\u0000 is not supported");
        }
        n = rc_jput_utf8(buf, n, cp);
        continue;
      }
      default:
        P->p--;
        free(buf);
        return rc_jfail(P, "bad escape '\\%c'", e ? e : '0');
    }
  }
  buf[n] = '\0';
  *out = buf;
  return 0;
}

/* a number in the RFC 8259 grammar: -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)? */
static inline int rc_jnumber(rc_jparser *P, double *out) {
  const char *s = P->p, *q = s;
  if (*q == '-') q++;
  if (*q == '0') {
    q++;
    if (rc_jis_digit(*q)) return rc_jfail(P, "leading zero in a number");
  } else if (rc_jis_digit(*q)) {
    while (rc_jis_digit(*q)) q++;
  } else {
    return rc_jfail(P, "expected a digit");
  }
  if (*q == '.') {
    q++;
    if (!rc_jis_digit(*q)) return rc_jfail(P, "expected a digit after '.'");
    while (rc_jis_digit(*q)) q++;
  }
  if (*q == 'e' || *q == 'E') {
    q++;
    if (*q == '+' || *q == '-') q++;
    if (!rc_jis_digit(*q)) return rc_jfail(P, "expected a digit in the exponent");
    while (rc_jis_digit(*q)) q++;
  }
  char tmp[64];
  size_t len = (size_t)(q - s);
  if (len >= sizeof tmp) return rc_jfail(P, "number too long");
  memcpy(tmp, s, len);
  tmp[len] = '\0';
  *out = strtod(tmp, NULL);
  P->p = q;
  return 0;
}

static inline int rc_jvalue_at(rc_jparser *P, rc_jvalue *v);

/* an object at P->p (on '{') */
static inline int rc_jobject(rc_jparser *P, rc_jvalue *v) {
  if (++P->depth > RC_JSON_MAX_DEPTH) return rc_jfail(P, "nested too deeply");
  v->type = RC_J_OBJECT;
  P->p++;
  rc_jskip_ws(P);
  if (*P->p == '}') {
    P->p++;
    P->depth--;
    return 0;
  }
  int cap = 0;
  for (;;) {
    rc_jskip_ws(P);
    if (*P->p != '"') return rc_jfail(P, "expected a string key");
    char *key = NULL;
    if (rc_jstring(P, &key) != 0) return -1;
    for (int i = 0; i < v->n; i++)
      if (strcmp(v->keys[i], key) == 0) {
        free(key);
        return rc_jfail(P, "duplicate key \"%s\"", v->keys[i]);
      }
    if (v->n == cap) {
      int ncap = cap ? 2 * cap : 8;
      char **k = realloc(v->keys, (size_t)ncap * sizeof *k);
      if (k) v->keys = k;
      rc_jvalue *vals = k ? realloc(v->values, (size_t)ncap * sizeof *vals) : NULL;
      if (!vals) {
        free(key);
        return rc_jfail(P, "out of memory");
      }
      v->values = vals;
      cap = ncap;
    }
    v->keys[v->n] = key;
    memset(&v->values[v->n], 0, sizeof v->values[v->n]);
    v->n++;
    rc_jskip_ws(P);
    if (*P->p != ':') return rc_jfail(P, "expected ':' after key \"%s\"", key);
    P->p++;
    if (rc_jvalue_at(P, &v->values[v->n - 1]) != 0) return -1;
    rc_jskip_ws(P);
    if (*P->p == ',') {
      P->p++;
      continue;
    }
    if (*P->p == '}') {
      P->p++;
      P->depth--;
      return 0;
    }
    return rc_jfail(P, "expected ',' or '}'");
  }
}

/* an array at P->p (on '[') */
static inline int rc_jarray(rc_jparser *P, rc_jvalue *v) {
  if (++P->depth > RC_JSON_MAX_DEPTH) return rc_jfail(P, "nested too deeply");
  v->type = RC_J_ARRAY;
  P->p++;
  rc_jskip_ws(P);
  if (*P->p == ']') {
    P->p++;
    P->depth--;
    return 0;
  }
  int cap = 0;
  for (;;) {
    if (v->n == cap) {
      int ncap = cap ? 2 * cap : 8;
      rc_jvalue *vals = realloc(v->values, (size_t)ncap * sizeof *vals);
      if (!vals) return rc_jfail(P, "out of memory");
      v->values = vals;
      cap = ncap;
    }
    memset(&v->values[v->n], 0, sizeof v->values[v->n]);
    v->n++;
    if (rc_jvalue_at(P, &v->values[v->n - 1]) != 0) return -1;
    rc_jskip_ws(P);
    if (*P->p == ',') {
      P->p++;
      continue;
    }
    if (*P->p == ']') {
      P->p++;
      P->depth--;
      return 0;
    }
    return rc_jfail(P, "expected ',' or ']'");
  }
}

/* any value, after optional whitespace */
static inline int rc_jvalue_at(rc_jparser *P, rc_jvalue *v) {
  rc_jskip_ws(P);
  char c = *P->p;
  if (c == '{') return rc_jobject(P, v);
  if (c == '"') {
    v->type = RC_J_STRING;
    return rc_jstring(P, &v->string);
  }
  if (c == '-' || rc_jis_digit(c)) {
    v->type = RC_J_NUMBER;
    return rc_jnumber(P, &v->number);
  }
  static const struct {
    const char *word;
    rc_jtype type;
  } words[] = {{"null", RC_J_NULL}, {"true", RC_J_TRUE}, {"false", RC_J_FALSE}};
  for (size_t i = 0; i < sizeof words / sizeof words[0]; i++) {
    size_t len = strlen(words[i].word);
    if (strncmp(P->p, words[i].word, len) == 0) {
      v->type = words[i].type;
      P->p += len;
      return 0;
    }
  }
  if (c == '[') return rc_jarray(P, v);
  if (c == '\0') return rc_jfail(P, "unexpected end of input");
  return rc_jfail(P, "unexpected character '%c'", c);
}

/* parse all of text as one JSON value; 0 ok, -1 with a message in err (and *out
 * freed and zeroed) */
static inline int rc_json_parse(const char *text, rc_jvalue *out, char *err, size_t err_size) {
  rc_jparser P = {text, text, 0, err, err_size};
  memset(out, 0, sizeof *out);
  if (err && err_size) err[0] = '\0';
  int rc = rc_jvalue_at(&P, out);
  if (rc == 0) {
    rc_jskip_ws(&P);
    if (*P.p != '\0') rc = rc_jfail(&P, "trailing characters after the value");
  }
  if (rc != 0) rc_json_free(out);
  return rc;
}

/* the member key of an object, or NULL (also when v is not an object) */
static inline const rc_jvalue *rc_json_member(const rc_jvalue *v, const char *key) {
  if (!v || v->type != RC_J_OBJECT) return NULL;
  for (int i = 0; i < v->n; i++)
    if (strcmp(v->keys[i], key) == 0) return &v->values[i];
  return NULL;
}

#endif
