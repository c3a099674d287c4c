/* rc_enums.c - name tables generated from the lists in rc_enums.h. */
#include "core/rc_enums.h"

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
