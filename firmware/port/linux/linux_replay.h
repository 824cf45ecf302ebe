/* strapcal-device — a session CSV replayed as the device's sensor. */
#ifndef SC_LINUX_REPLAY_H
#define SC_LINUX_REPLAY_H

#include <stddef.h>

#include "sc/comp.h"

typedef struct {
  double *t_s;          /* sample times, strictly increasing */
  sc_raw_sample_t *raw; /* counts and Q16.16 temperature, as the sensor delivers them */
  size_t count;
  double period_s; /* mean sample period, used for the gap when looping */
} sc_replay_t;

/* Load a session CSV with raw columns (t_s, acc_[xyz]_lsb, gyr_[xyz]_lsb, temp_degc; '#'
 * comment lines). Prints one line to stderr and returns non-zero on error. */
int sc_replay_load(sc_replay_t *r, const char *path);
void sc_replay_free(sc_replay_t *r);

#endif
