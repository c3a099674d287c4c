/* rc_yaml_file.c - YAML text into documents: a parameter file read whole within
 * the input limits, its base chain (outermost first, cycles refused), and the
 * text of a --set value or a default. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <yaml.h>

#include "params/rc_params.h"
#include "params/rc_params_internal.h"
#include "params/rc_path.h"
#include "params/rc_yaml_loader.h"

/* the text of errno errnum for messages */
static const char *rc_errno_text(int errnum, char *buf, size_t size) {
  snprintf(buf, size, "unknown error");
  if (errnum) strerror_r(errnum, buf, size);
  return buf;
}

/* ---- input limits ---- */

/* the 1-based line at which text[0, n) nests collections deeper than
 * RC_NEST_MAX, 0 when it does not. A cheap scan of the raw bytes, before libyaml
 * (whose scanner is quadratic in the flow depth): the depth is the number of
 * open [ and { plus the block indentation levels (each "- " entry one more);
 * quoted strings and comments are skipped. It may over-count (a bracket in a
 * block scalar), never under-count by more than a level. */
static int rc_nesting_line(const char *text, size_t n) {
  int indent[RC_NEST_MAX + 2], levels = 0, flow = 0, line = 1;
  bool line_start = true;
  char prev = '\n'; /* the previous byte; '\n' at the start of a line */
  char last = '\0'; /* the previous non-blank byte of the line, '\0' for none */
  for (size_t i = 0; i < n; i++) {
    if (line_start && flow == 0) {
      /* block indentation: pop deeper levels, push a deeper one */
      size_t j = i;
      while (j < n && text[j] == ' ') j++;
      while (j < n) {
        int col = (int)(j - i);
        bool blank = text[j] == '\n' || text[j] == '\r' || text[j] == '#';
        if (blank) break;
        while (levels > 0 && indent[levels - 1] > col) levels--;
        if (levels == 0 || indent[levels - 1] < col) indent[levels++] = col;
        if (levels + flow > RC_NEST_MAX) return line;
        /* "- " opens a sequence entry whose content sits deeper */
        if (text[j] != '-' || j + 1 >= n || (text[j + 1] != ' ' && text[j + 1] != '\t')) break;
        j++;
        while (j < n && (text[j] == ' ' || text[j] == '\t')) j++;
        last = '-';
      }
      line_start = false;
    }
    char c = text[i];
    bool token_start = prev == ' ' || prev == '\t' || prev == '\n' || prev == '\r' ||
                       (flow > 0 && (prev == '[' || prev == '{' || prev == ',' || prev == ':'));
    if (c == '\n') {
      line++;
      line_start = true;
      last = '\0';
    } else if (c == '#' && (prev == ' ' || prev == '\t' || prev == '\n')) {
      while (i + 1 < n && text[i + 1] != '\n') i++;
    } else if ((c == '"' || c == '\'') && token_start) {
      /* a quoted scalar, maybe over several lines */
      for (i++; i < n; i++) {
        if (text[i] == '\n') line++;
        if (c == '"' && text[i] == '\\') {
          if (i + 1 < n && text[i + 1] == '\n') line++;
          i++;
        } else if (text[i] == c) {
          if (c == '\'' && i + 1 < n && text[i + 1] == '\'') {
            i++;
            continue;
          }
          break;
        }
      }
      last = c;
      prev = c;
      continue;
    } else if ((c == '[' || c == '{') &&
               (flow > 0 || (token_start && (last == '\0' || last == ':' || last == '-' ||
                                             last == '?')))) {
      if (++flow + levels > RC_NEST_MAX) return line;
    } else if ((c == ']' || c == '}') && flow > 0) {
      flow--;
    }
    if (c != ' ' && c != '\t' && c != '\n' && c != '\r') last = c;
    prev = c;
  }
  return 0;
}

/* the text of a file, read whole (at most RC_FILE_BYTES_MAX bytes) and checked
 * for its nesting depth; *out is malloc'ed and NUL-terminated */
static rc_status rc_slurp(rc_loader *L, FILE *f, const char *file, char **out, size_t *len) {
  size_t cap = 0, n = 0;
  char *buf = NULL;
  *out = NULL;
  for (;;) {
    if (n == cap) {
      size_t next = cap ? 2 * cap : 16384;
      if (next > RC_FILE_BYTES_MAX + 1) next = RC_FILE_BYTES_MAX + 1;
      char *grown = next > cap ? realloc(buf, next + 1) : NULL;
      if (!grown) {
        free(buf);
        return rc_fail(L->diag, RC_ERR_NOMEM, file, NULL, NULL, "out of memory");
      }
      buf = grown;
      cap = next;
    }
    size_t got = fread(buf + n, 1, cap - n, f);
    n += got;
    if (n > RC_FILE_BYTES_MAX) {
      free(buf);
      return rc_fail(L->diag, RC_ERR_VALUE, file, NULL, NULL,
                     "the file is larger than %d bytes (1 MiB); expected a parameter file of "
                     "at most 1 MiB",
                     RC_FILE_BYTES_MAX);
    }
    if (got == 0) break;
  }
  if (ferror(f)) {
    int errnum = errno;
    free(buf);
    return rc_fail(L->diag, RC_ERR_IO, file, NULL, NULL, "cannot read the parameter file: %s",
                   rc_errno_text(errnum, (char[256]){""}, 256));
  }
  buf[n] = '\0';
  int line = rc_nesting_line(buf, n);
  if (line > 0) {
    free(buf);
    return rc_fail(L->diag, RC_ERR_SYNTAX, rc_yaml_where(L, line, (char[600]){""}, 600), NULL,
                   NULL,
                   "nested deeper than %d levels; expected at most %d nested mappings and lists",
                   RC_NEST_MAX, RC_NEST_MAX);
  }
  *out = buf;
  *len = n;
  return RC_OK;
}

/* ---- files and the base chain ---- */

/* a libyaml parser failure as RC_ERR_SYNTAX */
static rc_status rc_syntax_error(rc_loader *L, const yaml_parser_t *parser, const char *file) {
  char ctx[200] = "";
  const char *problem = parser->problem ? parser->problem : "cannot parse";
  if (parser->error == YAML_READER_ERROR) {
    snprintf(L->diag->msg, sizeof L->diag->msg,
             "%s: YAML syntax error: %s at byte %zu; expected UTF-8 text", file, problem,
             parser->problem_offset);
    return RC_ERR_SYNTAX;
  }
  if (parser->context)
    snprintf(ctx, sizeof ctx, " (%s at line %zu)", parser->context, parser->context_mark.line + 1);
  snprintf(L->diag->msg, sizeof L->diag->msg,
           "%s:%zu:%zu: YAML syntax error: %s%s; expected valid YAML", file,
           parser->problem_mark.line + 1, parser->problem_mark.column + 1, problem, ctx);
  return RC_ERR_SYNTAX;
}

/* load the one document of a parser; a second document is an error */
static rc_status rc_load_doc(rc_loader *L, yaml_parser_t *parser, const char *file,
                             yaml_document_t *doc) {
  yaml_document_t extra;
  if (!yaml_parser_load(parser, doc)) return rc_syntax_error(L, parser, file);
  if (!yaml_parser_load(parser, &extra)) {
    yaml_document_delete(doc);
    return rc_syntax_error(L, parser, file);
  }
  bool more = yaml_document_get_root_node(&extra) != NULL;
  yaml_document_delete(&extra);
  if (!more) return RC_OK;
  yaml_document_delete(doc);
  snprintf(L->diag->msg, sizeof L->diag->msg,
           "%s: more than one YAML document; expected one parameter set per file", file);
  return RC_ERR_SYNTAX;
}

/* read and parse the open file f; on success *doc must be deleted by the caller */
static rc_status rc_read_file(rc_loader *L, FILE *f, const char *file, yaml_document_t *doc) {
  yaml_parser_t parser;
  char *text = NULL;
  size_t len = 0;
  rc_status st = rc_slurp(L, f, file, &text, &len);
  if (st != RC_OK) return st;
  if (!yaml_parser_initialize(&parser)) {
    free(text);
    return rc_fail(L->diag, RC_ERR_NOMEM, file, NULL, NULL, "out of memory");
  }
  yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
  st = rc_load_doc(L, &parser, file, doc);
  yaml_parser_delete(&parser);
  free(text);
  return st;
}

/* the top-level base key of a document, or NULL */
static const yaml_node_t *rc_find_base(yaml_document_t *doc, const yaml_node_t **key) {
  const yaml_node_t *root = yaml_document_get_root_node(doc);
  if (!root || root->type != YAML_MAPPING_NODE) return NULL;
  for (int i = 0; i < rc_pair_count(root); i++) {
    *key = rc_pair_key(doc, root, i);
    if (!strcmp(rc_scalar(*key), "base")) return rc_pair_value(doc, root, i);
  }
  return NULL;
}

/* the path of a base file: relative to the directory of the including file */
static rc_status rc_base_path(rc_loader *L, const char *from, const yaml_node_t *value, char *out,
                              size_t size) {
  const char *base = rc_scalar(value);
  if (!base || !*base || rc_is_null(value))
    return rc_err(L, rc_line(value), "base", RC_ERR_VALUE,
                  "not a file name; expected base: other.yaml (relative to this file)");
  if (!rc_path_relative(from, base, out, size))
    return rc_err(L, rc_line(value), "base", RC_ERR_IO, "path too long; expected at most %zu bytes",
                  size - 1);
  return RC_OK;
}

/* the root of a file must be a mapping of sections (or empty); its keys once */
static rc_status rc_check_root(rc_loader *L, yaml_document_t *doc) {
  const yaml_node_t *root = yaml_document_get_root_node(doc);
  if (!root || rc_is_null(root)) return RC_OK;
  if (root->type != YAML_MAPPING_NODE)
    return rc_err(L, rc_line(root), NULL, RC_ERR_VALUE,
                  "the file is not a mapping; expected sections like solver:, synchronizer:");
  return rc_yaml_check_mapping(L, doc, root, "");
}

/* identity of a file, for cycles in the base chain */
typedef struct rc_file_id {
  dev_t dev;
  ino_t ino;
} rc_file_id;

/* read the file at path and its base chain into docs[], outermost first; the
 * file names go to files[] (*n_files of them) */
rc_status rc_yaml_read_chain(rc_loader *L, const char *path, rc_chain_files files, int *n_files,
                               yaml_document_t *docs, int *n_docs) {
  rc_file_id ids[RC_CHAIN_MAX];
  char next[sizeof files[0]];
  int base_line = 0;
  if (strlen(path) >= sizeof files[0])
    return rc_fail(L->diag, RC_ERR_IO, path, NULL, NULL, "path too long");
  snprintf(next, sizeof next, "%s", path);
  for (int k = 0;; k++) {
    struct stat sb;
    L->file = k ? files[k - 1] : NULL;
    if (k == RC_CHAIN_MAX)
      return rc_err(L, base_line, "base", RC_ERR_VALUE,
                    "the base chain is longer than %d files; expected at most %d", RC_CHAIN_MAX,
                    RC_CHAIN_MAX);
    if (stat(next, &sb) != 0) {
      char why[256] = "error";
      if (k == 0)
        return rc_fail(L->diag, RC_ERR_IO, next, NULL, NULL, "cannot open the parameter file: %s",
                       rc_errno_text(errno, (char[256]){""}, 256));
      strerror_r(errno, why, sizeof why);
      return rc_err(L, base_line, "base", RC_ERR_IO,
                    "cannot open \"%s\": %s; expected a readable parameter file", next, why);
    }
    for (int j = 0; j < k; j++)
      if (ids[j].dev == sb.st_dev && ids[j].ino == sb.st_ino)
        return rc_err(L, base_line, "base", RC_ERR_VALUE,
                      "\"%s\" is already in the base chain (a cycle); expected a chain of "
                      "different files",
                      next);
    if (S_ISDIR(sb.st_mode)) {
      if (k == 0)
        return rc_fail(L->diag, RC_ERR_IO, next, NULL, NULL,
                       "is a directory; expected a parameter file (YAML)");
      return rc_err(L, base_line, "base", RC_ERR_IO,
                    "\"%s\" is a directory; expected a parameter file (YAML)", next);
    }
    /* it exists: a file that cannot be opened is named at the base: key */
    FILE *f = fopen(next, "rb");
    if (!f) {
      char why[256];
      rc_errno_text(errno, why, sizeof why);
      if (k == 0)
        return rc_fail(L->diag, RC_ERR_IO, next, NULL, NULL, "cannot open the parameter file: %s",
                       why);
      return rc_err(L, base_line, "base", RC_ERR_IO,
                    "cannot open \"%s\": %s; expected a readable parameter file", next, why);
    }
    ids[k].dev = sb.st_dev;
    ids[k].ino = sb.st_ino;
    memcpy(files[k], next, sizeof next);
    *n_files = k + 1;
    L->file = files[k];
    rc_status st = rc_read_file(L, f, files[k], &docs[k]);
    fclose(f);
    if (st != RC_OK) return st;
    *n_docs = k + 1;
    st = rc_check_root(L, &docs[k]);
    if (st != RC_OK) return st;
    /* the file named on the command line holds nothing (empty, or only comments):
     * what a missing required key is then blamed on */
    const yaml_node_t *root = yaml_document_get_root_node(&docs[k]);
    if (k == 0) L->empty_file = !root || rc_is_null(root);
    const yaml_node_t *key = NULL, *base = rc_find_base(&docs[k], &key);
    if (!base) return RC_OK;
    base_line = rc_line(key);
    st = rc_base_path(L, files[k], base, next, sizeof next);
    if (st != RC_OK) return st;
  }
}

/* ---- defaults, overrides, required keys ---- */

/* parse text (YAML) into a document; an empty text is an error */
rc_status rc_yaml_parse_text(rc_loader *L, const char *text, const char *label,
                               yaml_document_t *doc) {
  yaml_parser_t parser;
  size_t len = strlen(text);
  if (len > RC_FILE_BYTES_MAX)
    return rc_err(L, 0, label, RC_ERR_VALUE, "the value is %zu bytes long; expected at most %d",
                  len, RC_FILE_BYTES_MAX);
  if (rc_nesting_line(text, len) > 0)
    return rc_err(L, 0, label, RC_ERR_SYNTAX,
                  "nested deeper than %d levels; expected at most %d nested mappings and lists",
                  RC_NEST_MAX, RC_NEST_MAX);
  if (!yaml_parser_initialize(&parser)) return rc_err(L, 0, label, RC_ERR_NOMEM, "out of memory");
  yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
  rc_status st = RC_OK;
  if (!yaml_parser_load(&parser, doc)) {
    st = rc_err(L, 0, label, RC_ERR_SYNTAX,
                "YAML syntax error in the value at column %zu: %s; expected a YAML value",
                parser.problem_mark.column + 1, parser.problem ? parser.problem : "cannot parse");
    goto cleanup;
  }
  if (!yaml_document_get_root_node(doc)) {
    yaml_document_delete(doc);
    st = rc_err(L, 0, label, RC_ERR_VALUE, "missing value; expected %s=<value>", label);
  }
cleanup:
  yaml_parser_delete(&parser);
  return st;
}

/* ---- one read ---- */

void rc_yaml_read_begin(rc_yaml_read *r, rc_param_set *set, rc_diag *diag) {
  diag->msg[0] = '\0';
  rc_loader_init(&r->L, set, diag);
  r->n_docs = 0;
}

void rc_yaml_read_end(rc_yaml_read *r) {
  for (int k = 0; k < r->n_docs; k++) yaml_document_delete(&r->docs[k]);
  r->n_docs = 0;
}
