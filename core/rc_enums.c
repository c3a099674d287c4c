/* rc_enums.c - name tables generated from the lists in rc_enums.h. */
#include "core/rc_enums.h"

#include <stdio.h>
#include <string.h>

#define RC_NAME_(s, n) n,
const char *const rc_phase_names[] = {RC_PHASE_LIST(RC_NAME_) NULL};
const char *const rc_ctrl_state_names[] = {RC_CTRL_LIST(RC_NAME_) NULL};
const char *const rc_outcome_names[] = {RC_OUTCOME_LIST(RC_NAME_) NULL};
const char *const rc_drag_model_names[] = {RC_DRAG_MODEL_LIST(RC_NAME_) NULL};
const char *const rc_reflection_names[] = {RC_REFLECTION_LIST(RC_NAME_) NULL};
const char *const rc_command_names[] = {RC_COMMAND_LIST(RC_NAME_) NULL};
const char *const rc_mode_names[] = {RC_MODE_LIST(RC_NAME_) NULL};
const char *const rc_start_names[] = {RC_START_LIST(RC_NAME_) NULL};
const char *const rc_plan_names[] = {RC_PLAN_LIST(RC_NAME_) NULL};
const char *const rc_gear_names[] = {RC_GEAR_LIST(RC_NAME_) NULL};
const char *const rc_shaft_names[] = {RC_SHAFT_LIST(RC_NAME_) NULL};
#undef RC_NAME_

const char *rc_phase_name(rc_phase v) {
  return (v >= 0 && v < RC_PHASE_COUNT_) ? rc_phase_names[v] : "?";
}

const char *rc_ctrl_state_name(rc_ctrl_state v) {
  return (v >= 0 && v < RC_CTRL_COUNT_) ? rc_ctrl_state_names[v] : "?";
}

const char *rc_outcome_name(rc_outcome v) {
  return (v >= 0 && v < RC_OUTCOME_COUNT_) ? rc_outcome_names[v] : "?";
}

int rc_enum_lookup(const char *const *names, const char *name) {
  for (int i = 0; names[i]; i++)
    if (strcmp(names[i], name) == 0) return i;
  return -1;
}

/* the expected form, in every message of the parse */
#define RC_FAILURE_LIST_TEXT                                                   \
  "expected a comma-separated list of BLOCKOUT, SYNC_FAIL, EARLY_UNBLOCK, " \
  "DESYNC_ABORT, TIMEOUT, NUMERIC"

static bool rc_blank(char c) { return c == ' ' || c == '\t'; }

bool rc_outcome_set_parse(const char *list, unsigned *set, char *err, size_t err_size) {
  *set = 0;
  if (!list[strspn(list, " \t")]) {
    snprintf(err, err_size, "an empty failure set; expected e.g. BLOCKOUT,SYNC_FAIL");
    return false;
  }
  for (const char *p = list;; p++) {
    /* one item: p .. the next comma, without the blanks around it */
    size_t len = strcspn(p, ",");
    const char *next = p + len;
    while (len && rc_blank(*p)) p++, len--;
    while (len && rc_blank(p[len - 1])) len--;
    if (!len) {
      snprintf(err, err_size, "an empty item in the failure set '%.64s'; " RC_FAILURE_LIST_TEXT,
               list);
      return false;
    }
    int found = -1;
    for (int o = 0; o < RC_OUTCOME_COUNT_; o++)
      if ((RC_OUTCOME_FAILURE_BITS >> o & 1u) && strlen(rc_outcome_names[o]) == len &&
          !strncmp(rc_outcome_names[o], p, len))
        found = o;
    if (found < 0) {
      snprintf(err, err_size, "'%.*s' is no failure outcome; " RC_FAILURE_LIST_TEXT,
               (int)(len > 64 ? 64 : len), p);
      return false;
    }
    if (*set & (1u << (unsigned)found)) {
      snprintf(err, err_size, "'%s' is named twice; " RC_FAILURE_LIST_TEXT ", each once",
               rc_outcome_names[found]);
      return false;
    }
    *set |= 1u << (unsigned)found;
    if (!*next) return true;
    p = next;
  }
}

void rc_outcome_set_format(unsigned set, char *buf, size_t size) {
  size_t n = 0;
  if (size) buf[0] = '\0';
  for (int o = 0; o < RC_OUTCOME_COUNT_; o++) {
    if (!(set & (1u << (unsigned)o))) continue;
    int k = snprintf(n < size ? buf + n : NULL, n < size ? size - n : 0, "%s%s", n ? "," : "",
                     rc_outcome_names[o]);
    if (k > 0) n += (size_t)k;
  }
}

rc_shaft rc_gear_shaft(rc_gear g) {
  switch (g) {
    case RC_GEAR_1:
    case RC_GEAR_3:
    case RC_GEAR_5:
    case RC_GEAR_7:
      return RC_SHAFT_ODD;
    default:
      return RC_SHAFT_EVEN;
  }
}
