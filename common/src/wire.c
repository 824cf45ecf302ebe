/* strapcal — encoders and decoders of the device's wire records (sc/wire.h). */
#include "sc/wire.h"

#include "sc/le.h"

const char *sc_nrc_name(uint8_t nrc) {
  switch (nrc) {
    case SC_NRC_POSITIVE_RESPONSE: return "positiveResponse";
    case SC_NRC_GENERAL_REJECT: return "generalReject";
    case SC_NRC_SERVICE_NOT_SUPPORTED: return "serviceNotSupported";
    case SC_NRC_SUBFUNCTION_NOT_SUPPORTED: return "subFunctionNotSupported";
    case SC_NRC_INCORRECT_LENGTH: return "incorrectMessageLengthOrInvalidFormat";
    case SC_NRC_RESPONSE_TOO_LONG: return "responseTooLong";
    case SC_NRC_BUSY_REPEAT_REQUEST: return "busyRepeatRequest";
    case SC_NRC_CONDITIONS_NOT_CORRECT: return "conditionsNotCorrect";
    case SC_NRC_REQUEST_SEQUENCE_ERROR: return "requestSequenceError";
    case SC_NRC_REQUEST_OUT_OF_RANGE: return "requestOutOfRange";
    case SC_NRC_SECURITY_ACCESS_DENIED: return "securityAccessDenied";
    case SC_NRC_INVALID_KEY: return "invalidKey";
    case SC_NRC_EXCEEDED_ATTEMPTS: return "exceededNumberOfAttempts";
    case SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED: return "requiredTimeDelayNotExpired";
    case SC_NRC_GENERAL_PROGRAMMING_FAILURE: return "generalProgrammingFailure";
    case SC_NRC_RESPONSE_PENDING: return "requestCorrectlyReceived-ResponsePending";
    case SC_NRC_SUBFUNCTION_NOT_SUPPORTED_IN_SESSION:
      return "subFunctionNotSupportedInActiveSession";
    case SC_NRC_SERVICE_NOT_SUPPORTED_IN_SESSION: return "serviceNotSupportedInActiveSession";
    default: return "unknownNRC";
  }
}

static void sc_wire_put_i32(uint8_t *p, int32_t v) { sc_le_put32(p, sc_i32_to_u32(v)); }
static int32_t sc_wire_get_i32(const uint8_t *p) { return sc_u32_to_i32(sc_le_get32(p)); }

/* ---- status FD01 ---- */

sc_status_t sc_status_record_encode(const sc_status_record_t *r, uint8_t *b, size_t cap,
                                    size_t *len) {
  if (r == 0 || b == 0 || len == 0) return SC_ERR_ARG;
  if (cap < SC_DEVICE_STATUS_LEN) return SC_ERR_BUF;
  b[0] = (uint8_t)SC_DEVICE_STATUS_VERSION;
  b[1] = r->flags;
  b[2] = r->active_slot;
  b[3] = r->session;
  const uint32_t w[12] = {r->image_seq,    r->cal_id,       r->field_seq,     r->samples,
                          r->saturations,  r->temp_clamps,  r->corrupt_slots, r->corrupt_field,
                          r->flash_errors, r->image_writes, r->resets,        r->max_erase};
  for (unsigned i = 0; i < 12u; ++i) sc_le_put32(b + 4u + 4u * i, w[i]);
  b[52] = r->field_source;
  b[53] = r->routine_state;
  b[54] = r->routine_reason;
  b[55] = r->stream_mode;
  b[56] = r->flags2;
  b[57] = r->sa_failed;
  sc_le_put16(b + 58, r->stream_epoch);
  sc_le_put32(b + 60, r->install_refused);
  sc_le_put32(b + 64, r->input_saturations);
  sc_le_put32(b + 68, r->overloads);
  *len = SC_DEVICE_STATUS_LEN;
  return SC_OK;
}

sc_status_t sc_status_record_decode(const uint8_t *b, size_t len, sc_status_record_t *out) {
  if (b == 0 || out == 0) return SC_ERR_ARG;
  if (len < 1u) return SC_ERR_LENGTH;
  if (b[0] < 1u || b[0] > SC_DEVICE_STATUS_VERSION) return SC_ERR_VERSION;
  const size_t want = b[0] == 1u   ? SC_DEVICE_STATUS_V1_LEN
                      : b[0] == 2u ? SC_DEVICE_STATUS_V2_LEN
                                   : SC_DEVICE_STATUS_LEN;
  if (len != want) return SC_ERR_LENGTH;
  sc_status_record_t r;
  r.version = b[0];
  r.flags = b[1];
  r.active_slot = b[2];
  r.session = b[3];
  uint32_t w[12];
  for (unsigned i = 0; i < 12u; ++i) w[i] = sc_le_get32(b + 4u + 4u * i);
  r.image_seq = w[0];
  r.cal_id = w[1];
  r.field_seq = w[2];
  r.samples = w[3];
  r.saturations = w[4];
  r.temp_clamps = w[5];
  r.corrupt_slots = w[6];
  r.corrupt_field = w[7];
  r.flash_errors = w[8];
  r.image_writes = w[9];
  r.resets = w[10];
  r.max_erase = w[11];
  r.field_source = b[52];
  r.routine_state = b[53];
  r.routine_reason = b[54];
  r.stream_mode = b[55];
  r.flags2 = 0;
  r.sa_failed = 0;
  r.stream_epoch = 0;
  r.install_refused = 0;
  if (r.version >= 2u) {
    r.flags2 = b[56];
    r.sa_failed = b[57];
    r.stream_epoch = sc_le_get16(b + 58);
    r.install_refused = sc_le_get32(b + 60);
  }
  r.input_saturations = 0;
  r.overloads = 0;
  if (r.version >= 3u) {
    r.input_saturations = sc_le_get32(b + 64);
    r.overloads = sc_le_get32(b + 68);
  }
  *out = r;
  return SC_OK;
}

/* ---- field bias FD02 ---- */

sc_status_t sc_field_bias_record_encode(const sc_q10_22_t bias_rad_s[SC_AXES], uint8_t *buf,
                                        size_t cap, size_t *len) {
  if (bias_rad_s == 0 || buf == 0 || len == 0) return SC_ERR_ARG;
  if (cap < SC_FIELD_BIAS_RECORD_LEN) return SC_ERR_BUF;
  for (unsigned i = 0; i < SC_AXES; ++i) sc_wire_put_i32(buf + 4u * i, bias_rad_s[i]);
  *len = SC_FIELD_BIAS_RECORD_LEN;
  return SC_OK;
}

sc_status_t sc_field_bias_record_decode(const uint8_t *buf, size_t len,
                                        sc_q10_22_t bias_rad_s[SC_AXES]) {
  if (buf == 0 || bias_rad_s == 0) return SC_ERR_ARG;
  if (len != SC_FIELD_BIAS_RECORD_LEN) return SC_ERR_LENGTH;
  for (unsigned i = 0; i < SC_AXES; ++i) bias_rad_s[i] = sc_wire_get_i32(buf + 4u * i);
  return SC_OK;
}

/* ---- stream configuration FD03 ---- */

sc_status_t sc_stream_config_encode(const sc_stream_config_t *c, uint8_t *buf, size_t cap,
                                    size_t *len) {
  if (c == 0 || buf == 0 || len == 0) return SC_ERR_ARG;
  if (cap < SC_STREAM_CONFIG_LEN) return SC_ERR_BUF;
  buf[0] = c->mode;
  sc_le_put16(buf + 1, c->rate_hz);
  sc_le_put16(buf + 3, c->base_id);
  *len = SC_STREAM_CONFIG_LEN;
  return SC_OK;
}

sc_status_t sc_stream_config_decode(const uint8_t *buf, size_t len, sc_stream_config_t *out) {
  if (buf == 0 || out == 0) return SC_ERR_ARG;
  if (len != SC_STREAM_CONFIG_LEN) return SC_ERR_LENGTH;
  if (buf[0] > SC_STREAM_BOTH) return SC_ERR_FIELD;
  out->mode = buf[0];
  out->rate_hz = sc_le_get16(buf + 1);
  out->base_id = sc_le_get16(buf + 3);
  return SC_OK;
}

/* ---- routine status record and options ---- */

sc_status_t sc_routine_record_encode(const sc_routine_record_t *r, uint8_t *buf, size_t cap,
                                     size_t *len) {
  if (r == 0 || buf == 0 || len == 0) return SC_ERR_ARG;
  if (cap < SC_ROUTINE_RECORD_LEN) return SC_ERR_BUF;
  buf[0] = r->state;
  buf[1] = r->reason;
  buf[2] = r->pose;
  buf[3] = r->progress_pct;
  buf[4] = r->committed;
  buf[5] = r->positions;
  for (unsigned i = 0; i < SC_AXES; ++i) {
    sc_wire_put_i32(buf + 6u + 4u * i, r->bias_rad_s[i]);
    sc_wire_put_i32(buf + 18u + 4u * i, r->sigma_rad_s[i]);
  }
  *len = SC_ROUTINE_RECORD_LEN;
  return SC_OK;
}

sc_status_t sc_routine_record_decode(const uint8_t *buf, size_t len, sc_routine_record_t *out) {
  if (buf == 0 || out == 0) return SC_ERR_ARG;
  if (len != SC_ROUTINE_RECORD_LEN) return SC_ERR_LENGTH;
  sc_routine_record_t r;
  r.state = buf[0];
  r.reason = buf[1];
  r.pose = buf[2];
  r.progress_pct = buf[3];
  r.committed = buf[4];
  r.positions = buf[5];
  for (unsigned i = 0; i < SC_AXES; ++i) {
    r.bias_rad_s[i] = sc_wire_get_i32(buf + 6u + 4u * i);
    r.sigma_rad_s[i] = sc_wire_get_i32(buf + 18u + 4u * i);
  }
  *out = r;
  return SC_OK;
}

sc_status_t sc_routine_opt_encode(const sc_routine_opt_t *o, int reversal, uint8_t *buf, size_t cap,
                                  size_t *len) {
  if (o == 0 || buf == 0 || len == 0) return SC_ERR_ARG;
  const size_t n = reversal ? SC_ROUTINE_REV_OPT_LEN : SC_ROUTINE_ZERO_OPT_LEN;
  if (cap < n) return SC_ERR_BUF;
  sc_wire_put_i32(buf, o->lat_udeg);
  sc_le_put16(buf + 4, o->duration_s);
  if (reversal) buf[6] = o->positions;
  *len = n;
  return SC_OK;
}

sc_status_t sc_routine_opt_decode(const uint8_t *buf, size_t len, int reversal,
                                  sc_routine_opt_t *out) {
  if (buf == 0 || out == 0) return SC_ERR_ARG;
  if (len != (reversal ? SC_ROUTINE_REV_OPT_LEN : SC_ROUTINE_ZERO_OPT_LEN)) return SC_ERR_LENGTH;
  out->lat_udeg = sc_wire_get_i32(buf);
  out->duration_s = sc_le_get16(buf + 4);
  out->positions = reversal ? buf[6] : 1u;
  return SC_OK;
}

/* ---- stream set ---- */

void sc_stream_set_encode(const sc_stream_set_t *s, uint8_t data[SC_STREAM_FRAMES][8]) {
  for (unsigned k = 0; k < 3u; ++k) {
    sc_wire_put_i32(data[k], s->v[2u * k]);
    sc_wire_put_i32(data[k] + 4, s->v[2u * k + 1u]);
  }
  sc_wire_put_i32(data[3], s->temp_degc);
  sc_le_put16(data[3] + 4, s->seq);
  data[3][6] = s->flags;
  data[3][7] = s->kind;
}

sc_status_t sc_stream_set_decode(const uint8_t data[SC_STREAM_FRAMES][8], sc_stream_set_t *out) {
  if (data == 0 || out == 0) return SC_ERR_ARG;
  if (data[3][7] != SC_STREAM_KIND_RAW && data[3][7] != SC_STREAM_KIND_COMP) return SC_ERR_FIELD;
  sc_stream_set_t s;
  for (unsigned k = 0; k < 3u; ++k) {
    s.v[2u * k] = sc_wire_get_i32(data[k]);
    s.v[2u * k + 1u] = sc_wire_get_i32(data[k] + 4);
  }
  s.temp_degc = sc_wire_get_i32(data[3]);
  s.seq = sc_le_get16(data[3] + 4);
  s.flags = data[3][6];
  s.kind = data[3][7];
  *out = s;
  return SC_OK;
}

const char *sc_field_reason_str(sc_field_reason_t r) {
  switch (r) {
    case SC_FIELD_OK: return "ok";
    case SC_FIELD_R_GYR_SPIKE: return "rate sample beyond the per-sample gate (motion)";
    case SC_FIELD_R_ACC_SPIKE: return "acceleration sample beyond the per-sample gate (bump)";
    case SC_FIELD_R_GYR_NOISE: return "rate variance beyond its gate (motion)";
    case SC_FIELD_R_ACC_NOISE: return "acceleration variance beyond its gate (vibration)";
    case SC_FIELD_R_MEAN_RATE: return "mean rate beyond the plausible bias (steady turn)";
    case SC_FIELD_R_TILT: return "gravity direction changed during the window";
    case SC_FIELD_R_GRAVITY: return "specific force is not local gravity";
    case SC_FIELD_R_SATURATED: return "saturated sample";
    case SC_FIELD_R_ROT_ANGLE: return "rotation between poses is not the nominal angle";
    case SC_FIELD_R_ROT_TILT: return "next pose is not a rotation about the vertical";
    case SC_FIELD_R_TIMEOUT: return "no rest in the next pose in time";
    case SC_FIELD_R_CALLER: return "aborted by the caller";
  }
  return "unknown reason";
}
