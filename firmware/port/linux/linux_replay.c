/* strapcal-device — session CSV loader for the replayed sensor.
 *
 * The format is the session CSV of docs/formats.md: one header row naming the columns with
 * their unit, '#' comment lines anywhere. The replay needs what a sensor delivers — counts —
 * so it requires the *_lsb columns; physical-unit sessions are refused with a clear message.
 * Counts are rounded to the nearest integer and must fit 24 bits (the comp.h int32 path), the
 * temperature is rounded to Q16.16 degC exactly as a sensor driver would deliver it.
 */
#include "linux_replay.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SC_RP_COLS 8

static const char *const sc_rp_names[SC_RP_COLS] = {"t_s",       "acc_x_lsb", "acc_y_lsb",
                                                    "acc_z_lsb", "gyr_x_lsb", "gyr_y_lsb",
                                                    "gyr_z_lsb", "temp_degc"};

static char *sc_rp_trim(char *s) {
  while (*s != '\0' && isspace((unsigned char)*s)) ++s;
  size_t n = strlen(s);
  while (n > 0 && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
  return s;
}

static int sc_rp_count(double v, int32_t *out) {
  if (!isfinite(v) || fabs(v) >= 8388608.0) return 1; /* |count| < 2^23 */
  *out = (int32_t)lround(v);
  return 0;
}

int sc_replay_load(sc_replay_t *r, const char *path) {
  memset(r, 0, sizeof *r);
  FILE *in = fopen(path, "r");
  if (in == NULL) {
    fprintf(stderr, "strapcal-device: cannot open session %s: %s\n", path, strerror(errno));
    return 1;
  }
  char line[4096];
  int col_of[SC_RP_COLS];
  int ncols = 0, have_header = 0;
  size_t cap = 0, lineno = 0;
  int rc = 1;
  while (fgets(line, sizeof line, in) != NULL) {
    ++lineno;
    if (strchr(line, '\n') == NULL && !feof(in)) {
      fprintf(stderr, "strapcal-device: %s:%zu: line too long\n", path, lineno);
      goto out;
    }
    char *s = sc_rp_trim(line);
    if (*s == '\0' || *s == '#') continue;
    char *fields[64];
    int nf = 0;
    for (char *tok = s;;) {
      char *comma = strchr(tok, ',');
      if (comma != NULL) *comma = '\0';
      if (nf == 64) {
        fprintf(stderr, "strapcal-device: %s:%zu: too many columns\n", path, lineno);
        goto out;
      }
      fields[nf++] = sc_rp_trim(tok);
      if (comma == NULL) break;
      tok = comma + 1;
    }
    if (!have_header) {
      for (int k = 0; k < SC_RP_COLS; ++k) {
        col_of[k] = -1;
        for (int i = 0; i < nf; ++i)
          if (strcmp(fields[i], sc_rp_names[k]) == 0) col_of[k] = i;
        if (col_of[k] < 0) {
          fprintf(stderr,
                  "strapcal-device: %s: no column %s: the replay needs a raw session "
                  "(t_s, acc_*_lsb, gyr_*_lsb, temp_degc)\n",
                  path, sc_rp_names[k]);
          goto out;
        }
      }
      ncols = nf;
      have_header = 1;
      continue;
    }
    if (nf != ncols) {
      fprintf(stderr, "strapcal-device: %s:%zu: %d columns, header has %d\n", path, lineno, nf,
              ncols);
      goto out;
    }
    double v[SC_RP_COLS];
    for (int k = 0; k < SC_RP_COLS; ++k) {
      char *end = NULL;
      errno = 0;
      v[k] = strtod(fields[col_of[k]], &end);
      if (end == fields[col_of[k]] || *end != '\0' || errno != 0 || !isfinite(v[k])) {
        fprintf(stderr, "strapcal-device: %s:%zu: column %s: not a number\n", path, lineno,
                sc_rp_names[k]);
        goto out;
      }
    }
    if (r->count == cap) {
      cap = cap ? 2 * cap : 4096;
      double *nt = (double *)realloc(r->t_s, cap * sizeof *nt);
      if (nt == NULL) goto oom;
      r->t_s = nt;
      sc_raw_sample_t *nr = (sc_raw_sample_t *)realloc(r->raw, cap * sizeof *nr);
      if (nr == NULL) goto oom;
      r->raw = nr;
    }
    if (r->count > 0 && !(v[0] > r->t_s[r->count - 1])) {
      fprintf(stderr, "strapcal-device: %s:%zu: t_s does not increase\n", path, lineno);
      goto out;
    }
    sc_raw_sample_t *smp = &r->raw[r->count];
    for (int a = 0; a < SC_AXES; ++a)
      if (sc_rp_count(v[1 + a], &smp->acc_lsb[a]) || sc_rp_count(v[4 + a], &smp->gyr_lsb[a])) {
        fprintf(stderr, "strapcal-device: %s:%zu: count out of the 24-bit range\n", path, lineno);
        goto out;
      }
    if (fabs(v[7]) >= 32767.0) {
      fprintf(stderr, "strapcal-device: %s:%zu: temperature out of range\n", path, lineno);
      goto out;
    }
    smp->temp_degc = (sc_q16_16_t)lround(v[7] * 65536.0);
    r->t_s[r->count++] = v[0];
  }
  if (ferror(in)) {
    fprintf(stderr, "strapcal-device: %s: read error\n", path);
    goto out;
  }
  if (r->count < 2) {
    fprintf(stderr, "strapcal-device: %s: fewer than 2 samples\n", path);
    goto out;
  }
  r->period_s = (r->t_s[r->count - 1] - r->t_s[0]) / (double)(r->count - 1);
  rc = 0;
  goto out;
oom:
  fprintf(stderr, "strapcal-device: out of memory reading %s\n", path);
out:
  fclose(in);
  if (rc != 0) sc_replay_free(r);
  return rc;
}

void sc_replay_free(sc_replay_t *r) {
  free(r->t_s);
  free(r->raw);
  memset(r, 0, sizeof *r);
}
