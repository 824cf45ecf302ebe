/* strapcal — the device core (sc/device.h): the glue between the protocol servers (UDS on
 * ISO-TP, the I2C target), the parameter store, the compensation, the in-field routines and the
 * sample stream. Layouts of every DID and record: docs/protocol.md, "Device simulator bus and
 * sample stream".
 *
 * Rules this file enforces (issue: parameter protocol):
 * - A written image is decoded and validated (sc_image_decode) before anything touches the
 *   flash: an invalid one gets NRC 0x31 and changes nothing. The store writes it to the slot
 *   that is not active, stepwise, while the server answers responsePending; only when the store
 *   reports the write complete is the new image read back from the flash and installed in the
 *   compensation. A failed write gets 0x72 and the old parameters stay active, in flash and in
 *   RAM.
 * - The image DID reads the active slot from the flash (sc_store_image_read checks its CRC), so
 *   it returns exactly the bytes that were written.
 * - One operation at a time per device, whichever bus started it: a second one gets 0x22.
 * - A routine is refused (0x22) when the sensor moved in the last quarter second, or when no
 *   calibration is active; a routine that sees motion while measuring is aborted by its gates
 *   and reports why in its status record.
 * - ECUReset is performed after its positive response has left: the store is mounted again,
 *   the compensation re-initialised from it, the servers restarted (default session, locked).
 *   The SecurityAccess attempt counter and lock-out survive the reset on purpose: otherwise a
 *   reset would be a way around the lock-out (ISO 14229-1 §10.4: the delay applies after
 *   power-on as well).
 */
#include "sc/device.h"

#include "device_dcan.h"
#include "sc/image.h"
#include "sc/le.h"
#include "sc/version.h"

/* Rate above which the sensor counts as moving: 0.035 rad/s (2 deg/s) in Q10.22. Far above a
 * MEMS gyro's noise per sample at 200 Hz (~0.04 deg/s) and any plausible residual bias after a
 * factory calibration (< 1 deg/s), far below a hand-held rotation (tens of deg/s). */
#define SC_DEV_MOTION_RATE_Q22 146801
/* micro-degrees -> Q3.29 rad: round(2^29 * pi / 180e6 * 2^32). */
#define SC_DEV_UDEG_TO_Q29_Q32 40244552545LL
#define SC_DEV_MAX_STEPS_PER_POLL 16u

static const sc_uds_did_desc_t sc_dev_dids[] = {
    {SC_DID_SERIAL_NUMBER, SC_UDS_DID_READ, 0},
    {SC_DID_FW_VERSION, SC_UDS_DID_READ, 0},
    /* Any length: the image decoder judges it (0x31), a later format may be longer. */
    {SC_DID_PARAM_IMAGE, SC_UDS_DID_READ | SC_UDS_DID_WRITE, 0},
    {SC_DID_STATUS, SC_UDS_DID_READ, 0},
    {SC_DID_FIELD_BIAS, SC_UDS_DID_READ | SC_UDS_DID_WRITE, 12},
    {SC_DID_STREAM, SC_UDS_DID_READ | SC_UDS_DID_WRITE, 1},
};
static const uint16_t sc_dev_rids[] = {SC_RID_ZERO_RATE, SC_RID_REVERSAL};

void sc_device_config_default(sc_device_config_t *cfg) {
  cfg->can_request_id = SC_CAN_ID_REQUEST;
  cfg->can_response_id = SC_CAN_ID_RESPONSE;
  cfg->stream_base_id = SC_CAN_ID_STREAM_BASE;
  cfg->stream_mode = SC_STREAM_COMP;
  cfg->sample_rate_hz = 200u;
  for (unsigned i = 0; i < SC_UDS_SECRET_LEN; ++i) cfg->secret[i] = 0;
  cfg->gyr_density_rad_s = 0;
  cfg->gyr_bias_instability_rad_s = 0;
  cfg->acc_density_mps2 = 0;
  cfg->acc_bias_instability_mps2 = 0;
  cfg->dcan_enable = 0;
  cfg->dcan_node_id = 0;
  cfg->dcan_rawimu_hz = 50u;
  for (unsigned i = 0; i < 16u; ++i) cfg->unique_id[i] = 0;
}

static uint32_t sc_dev_now(const sc_device_t *d) { return d->port->now_ms(d->port->ctx); }

static int sc_dev_routine_running(const sc_device_t *d) {
  const sc_field_state_t st = sc_field_state(&d->field);
  return d->routine_rid != 0 && (st == SC_FIELD_MEASURE || st == SC_FIELD_ROTATE);
}

/* Feed the running field routine. The routines measure the model's field bias b_field
 * (docs/field.md), so they see the output before the field correction: a re-run measures the
 * same bias again instead of the residual of the one applied (which it then stored in place of
 * it, dropping the correction, until 2026-12-24). */
static void sc_dev_feed_field(sc_device_t *d, const sc_comp_sample_t *c) {
  sc_comp_sample_t u = *c;
  for (unsigned i = 0; i < SC_AXES; ++i) {
    const int64_t w = (int64_t)c->gyr_rad_s[i] + (int64_t)d->field_bias.bias_rad_s[i];
    u.gyr_rad_s[i] = w > INT32_MAX ? INT32_MAX : (w < INT32_MIN ? INT32_MIN : (int32_t)w);
  }
  (void)sc_field_feed(&d->field, &u);
}

static int sc_dev_moving(const sc_device_t *d) { return d->still_count < d->motion_hold; }

/* Install the store's active image and field bias into the compensation. Leaves the previous
 * compensation in place when the store has no valid image, or when the compensation refuses
 * the stored image (counted in install_refused; the status DID then reports that the stored
 * image is not the one in use). Since sc_cal_validate holds the accumulator limits of
 * sc_comp_init, a written image is refused before it is stored; a
 * refusal here means an image stored by another firmware, or a flash read that changed. */
static void sc_dev_install(sc_device_t *d) {
  uint8_t img[SC_IMAGE_MAX_SIZE];
  uint32_t len = 0;
  sc_status_t st = sc_store_image_read(&d->store, img, sizeof img, &len);
  if (st == SC_ERR_CRC) st = sc_store_image_read(&d->store, img, sizeof img, &len); /* fallback */
  sc_field_bias_t fb;
  if (sc_store_field_read(&d->store, &fb) == SC_OK) {
    d->field_bias = fb;
    d->field_stored = 1;
  } else {
    for (unsigned i = 0; i < SC_AXES; ++i) {
      d->field_bias.bias_rad_s[i] = 0;
      d->field_bias.sigma_rad_s[i] = 0;
    }
    d->field_bias.source = (uint8_t)SC_FIELD_SRC_NONE;
    d->field_stored = 0;
  }
  d->stored_in_use = 0;
  if (st != SC_OK) return;
  sc_cal_t cal;
  if (sc_image_decode(img, len, &cal) != SC_OK ||
      sc_comp_init(&d->comp, &cal, d->field_bias.bias_rad_s) != SC_OK) {
    d->stats.install_refused++;
    return;
  }
  sc_comp_set_rate(&d->comp, d->cfg.sample_rate_hz); /* the overload hold in samples */
  d->comp_valid = 1;
  d->stored_in_use = 1;
}

/* ---- routine status record ------------------------------------------------------------- */

static void sc_dev_routine_record(const sc_device_t *d, uint8_t *out, size_t *out_len) {
  sc_field_result_t r;
  (void)sc_field_result(&d->field, &r); /* zeroed unless a window completed */
  sc_routine_record_t rec;
  rec.state = (uint8_t)sc_field_state(&d->field);
  rec.reason = (uint8_t)sc_field_reason(&d->field);
  rec.pose = (uint8_t)d->field.pose;
  rec.progress_pct = (uint8_t)sc_field_progress_pct(&d->field);
  rec.committed = d->routine_committed;
  rec.positions = (uint8_t)d->field.positions;
  for (unsigned i = 0; i < SC_AXES; ++i) {
    rec.bias_rad_s[i] = r.bias_rad_s[i];
    rec.sigma_rad_s[i] = r.sigma_rad_s[i];
  }
  /* The callers checked cap >= SC_ROUTINE_RECORD_LEN. */
  (void)sc_routine_record_encode(&rec, out, SC_ROUTINE_RECORD_LEN, out_len);
}

/* ---- handlers (sc_uds_ops_t, shared by the UDS server and the I2C target) --------------- */

static void sc_dev_status(sc_device_t *d, uint8_t *b, size_t *len) {
  sc_store_status_t ss;
  sc_store_status(&d->store, &ss);
  uint8_t flags = 0;
  if (d->comp_valid) flags |= SC_DEVICE_ST_IMAGE_VALID;
  if (d->field_stored) flags |= SC_DEVICE_ST_FIELD_STORED;
  if (ss.worn) flags |= SC_DEVICE_ST_WORN;
  if (ss.op != SC_STORE_OP_NONE || d->op == SC_DEV_OP_IMAGE || d->op == SC_DEV_OP_FIELD ||
      d->op == SC_DEV_OP_COMMIT)
    flags |= SC_DEVICE_ST_WRITING;
  if (sc_dev_routine_running(d)) flags |= SC_DEVICE_ST_ROUTINE;
  if (sc_dev_moving(d)) flags |= SC_DEVICE_ST_MOVING;
  if (sc_uds_unlocked(&d->uds)) flags |= SC_DEVICE_ST_UNLOCKED;
  if (d->sa.locked_out) flags |= SC_DEVICE_ST_LOCKOUT;
  uint32_t max_erase = 0;
  for (unsigned i = 0; i < SC_STORE_SECTORS; ++i)
    if (ss.erase_count[i] > max_erase) max_erase = ss.erase_count[i];
  sc_status_record_t r;
  r.version = (uint8_t)SC_DEVICE_STATUS_VERSION;
  r.flags = flags;
  r.active_slot = ss.active_slot < 0 ? 0xFFu : (uint8_t)ss.active_slot;
  r.session = sc_uds_session(&d->uds);
  r.image_seq = ss.image_seq;
  r.cal_id = d->comp_valid ? d->comp.cal.cal_id : 0u;
  r.field_seq = ss.field_seq;
  r.samples = d->comp.sample_count;
  r.saturations = d->comp.saturation_count;
  r.temp_clamps = d->comp.temp_clamp_count;
  r.corrupt_slots = ss.corrupt_slot_count;
  r.corrupt_field = ss.corrupt_field_count;
  r.flash_errors = ss.flash_error_count;
  r.image_writes = ss.image_write_count;
  r.resets = d->stats.resets;
  r.max_erase = max_erase;
  r.field_source = d->field_bias.source;
  r.routine_state = (uint8_t)sc_field_state(&d->field);
  r.routine_reason = (uint8_t)sc_field_reason(&d->field);
  r.stream_mode = d->stream_mode;
  r.flags2 = 0;
  if (d->stored_in_use && ss.active_slot >= 0) r.flags2 |= SC_DEVICE_ST2_STORED_IN_USE;
  if (sc_sa_locked_out(&d->sa, sc_dev_now(d))) r.flags2 |= SC_DEVICE_ST2_SA_DELAY;
  r.sa_failed = d->sa.failed;
  r.stream_epoch = d->stream_epoch;
  r.install_refused = d->stats.install_refused;
  r.input_saturations = d->comp.input_sat_count;
  r.overloads = d->comp.overload_count;
  (void)sc_status_record_encode(&r, b, SC_DEVICE_STATUS_LEN, len);
}

static sc_nrc_t sc_dev_read_did(void *ctx, uint16_t did, uint8_t *buf, size_t cap, size_t *len) {
  sc_device_t *d = (sc_device_t *)ctx;
  switch (did) {
    case SC_DID_SERIAL_NUMBER:
      if (cap < SC_SERIAL_LEN) return SC_NRC_RESPONSE_TOO_LONG;
      /* Unknown (all NUL) until an image is active. */
      for (unsigned i = 0; i < SC_SERIAL_LEN; ++i)
        buf[i] = d->comp_valid ? (uint8_t)d->comp.cal.serial[i] : 0u;
      *len = SC_SERIAL_LEN;
      return SC_NRC_POSITIVE_RESPONSE;
    case SC_DID_FW_VERSION: {
      const char *v = sc_fw_version();
      size_t n = 0;
      while (v[n] != '\0') {
        if (n == cap) return SC_NRC_RESPONSE_TOO_LONG;
        buf[n] = (uint8_t)v[n];
        ++n;
      }
      *len = n;
      return SC_NRC_POSITIVE_RESPONSE;
    }
    case SC_DID_PARAM_IMAGE: {
      if (cap < SC_IMAGE_MAX_SIZE) return SC_NRC_RESPONSE_TOO_LONG;
      uint32_t n = 0;
      sc_status_t st = sc_store_image_read(&d->store, buf, (uint32_t)cap, &n);
      if (st == SC_ERR_CRC) st = sc_store_image_read(&d->store, buf, (uint32_t)cap, &n);
      if (st != SC_OK) return SC_NRC_CONDITIONS_NOT_CORRECT; /* no image stored */
      *len = n;
      return SC_NRC_POSITIVE_RESPONSE;
    }
    case SC_DID_STATUS:
      if (cap < SC_DEVICE_STATUS_LEN) return SC_NRC_RESPONSE_TOO_LONG;
      sc_dev_status(d, buf, len);
      return SC_NRC_POSITIVE_RESPONSE;
    case SC_DID_FIELD_BIAS:
      if (sc_field_bias_record_encode(d->field_bias.bias_rad_s, buf, cap, len) != SC_OK)
        return SC_NRC_RESPONSE_TOO_LONG;
      return SC_NRC_POSITIVE_RESPONSE;
    case SC_DID_STREAM: {
      /* rate_hz: the sensor's sample clock (cfg.sample_rate_hz), also when a simulator
       * replays it faster than real time (docs/protocol.md, "Sample stream"). */
      sc_stream_config_t sc;
      sc.mode = d->stream_mode;
      sc.rate_hz = (uint16_t)d->cfg.sample_rate_hz;
      sc.base_id = (uint16_t)d->cfg.stream_base_id;
      if (sc_stream_config_encode(&sc, buf, cap, len) != SC_OK) return SC_NRC_RESPONSE_TOO_LONG;
      return SC_NRC_POSITIVE_RESPONSE;
    }
    default: return SC_NRC_REQUEST_OUT_OF_RANGE;
  }
}

/* Start storing a field-bias record (a written DID FD02 or an accepted routine result); the
 * answer is 0x78 while the store's steps run (sc_dev_poll_pending), `op` says which. */
static sc_nrc_t sc_dev_field_write_start(sc_device_t *d, const sc_field_bias_t *fb, uint8_t op) {
  const sc_status_t st = sc_store_field_write_start(&d->store, fb);
  if (st == SC_ERR_BUSY) return SC_NRC_CONDITIONS_NOT_CORRECT;
  if (st != SC_OK) {
    d->stats.store_errors++;
    return SC_NRC_GENERAL_PROGRAMMING_FAILURE;
  }
  d->op_field = *fb;
  d->op = op;
  d->op_started = 1;
  return SC_NRC_RESPONSE_PENDING;
}

static sc_nrc_t sc_dev_write_did(void *ctx, uint16_t did, const uint8_t *data, size_t len) {
  sc_device_t *d = (sc_device_t *)ctx;
  switch (did) {
    case SC_DID_PARAM_IMAGE: {
      if (d->op != SC_DEV_OP_NONE) return SC_NRC_CONDITIONS_NOT_CORRECT;
      sc_cal_t cal;
      /* A valid image with a term the compensation does not apply would be refused like an
       * invalid one, never stored to be ignored (sc_comp_supports: today every term is). */
      if (sc_image_decode(data, len, &cal) != SC_OK || sc_comp_supports(&cal) != SC_OK) {
        d->stats.image_rejects++;
        return SC_NRC_REQUEST_OUT_OF_RANGE;
      }
      const sc_status_t st = sc_store_image_write_start(&d->store, data, (uint32_t)len);
      if (st == SC_ERR_BUSY) return SC_NRC_CONDITIONS_NOT_CORRECT;
      if (st != SC_OK) {
        d->stats.store_errors++;
        return SC_NRC_GENERAL_PROGRAMMING_FAILURE;
      }
      d->op = SC_DEV_OP_IMAGE;
      d->op_started = 1;
      return SC_NRC_RESPONSE_PENDING;
    }
    case SC_DID_FIELD_BIAS: {
      if (d->op != SC_DEV_OP_NONE) return SC_NRC_CONDITIONS_NOT_CORRECT;
      sc_field_bias_t fb;
      if (sc_field_bias_record_decode(data, len, fb.bias_rad_s) != SC_OK)
        return SC_NRC_INCORRECT_LENGTH;
      for (unsigned i = 0; i < SC_AXES; ++i) fb.sigma_rad_s[i] = 0;
      fb.source = (uint8_t)SC_FIELD_SRC_EXTERNAL;
      return sc_dev_field_write_start(d, &fb, SC_DEV_OP_FIELD);
    }
    case SC_DID_STREAM:
      if (len != 1u) return SC_NRC_INCORRECT_LENGTH;
      if (data[0] > SC_STREAM_BOTH) return SC_NRC_REQUEST_OUT_OF_RANGE;
      d->stream_mode = data[0];
      return SC_NRC_POSITIVE_RESPONSE;
    default: return SC_NRC_REQUEST_OUT_OF_RANGE;
  }
}

static int32_t sc_dev_udeg_to_q29(int32_t udeg) {
  const int64_t p = (int64_t)udeg * SC_DEV_UDEG_TO_Q29_Q32;
  /* Round to nearest: add half before the arithmetic shift (floor). */
  return (int32_t)((p + ((int64_t)1 << 31)) >> 32);
}

static sc_nrc_t sc_dev_routine_start(sc_device_t *d, uint16_t rid, const uint8_t *opt,
                                     size_t opt_len) {
  sc_routine_opt_t o;
  if (opt == 0 || sc_routine_opt_decode(opt, opt_len, rid == SC_RID_REVERSAL, &o) != SC_OK)
    return SC_NRC_INCORRECT_LENGTH;
  const int32_t lat_udeg = o.lat_udeg;
  const uint16_t duration_s = o.duration_s;
  if (lat_udeg < -90000000 || lat_udeg > 90000000) return SC_NRC_REQUEST_OUT_OF_RANGE;
  if (duration_s < 1u || duration_s > 3600u) return SC_NRC_REQUEST_OUT_OF_RANGE;
  const uint32_t positions = o.positions;
  if (rid == SC_RID_REVERSAL && positions != 2u && positions != 4u)
    return SC_NRC_REQUEST_OUT_OF_RANGE;
  if (d->op != SC_DEV_OP_NONE || sc_dev_routine_running(d)) return SC_NRC_CONDITIONS_NOT_CORRECT;
  if (!d->comp_valid) return SC_NRC_CONDITIONS_NOT_CORRECT; /* no calibration to correct */
  if (sc_dev_moving(d)) return SC_NRC_CONDITIONS_NOT_CORRECT;
  sc_field_config_t fc;
  sc_field_config_default(&fc, d->cfg.sample_rate_hz);
  fc.latitude_rad = sc_dev_udeg_to_q29(lat_udeg);
  /* The gates need the noise of this sensor model, not of a generic one. */
  if (d->cfg.gyr_density_rad_s > 0) fc.gyr_density_rad_s = d->cfg.gyr_density_rad_s;
  if (d->cfg.gyr_bias_instability_rad_s > 0)
    fc.gyr_bias_instability_rad_s = d->cfg.gyr_bias_instability_rad_s;
  if (d->cfg.acc_density_mps2 > 0) fc.acc_density_mps2 = d->cfg.acc_density_mps2;
  if (d->cfg.acc_bias_instability_mps2 > 0)
    fc.acc_bias_instability_mps2 = d->cfg.acc_bias_instability_mps2;
  /* The window: the requested duration in whole gate blocks, at least 4 blocks. */
  uint32_t blocks = (duration_s * d->cfg.sample_rate_hz + fc.block_samples / 2u) / fc.block_samples;
  if (blocks < 4u) blocks = 4u;
  fc.window_samples = blocks * fc.block_samples;
  fc.rev_positions = positions == 1u ? fc.rev_positions : positions;
  if (sc_field_config_check(&fc) != SC_OK) return SC_NRC_REQUEST_OUT_OF_RANGE;
  const sc_status_t st = rid == SC_RID_ZERO_RATE ? sc_field_start_zero_rate(&d->field, &fc)
                                                 : sc_field_start_reversal(&d->field, &fc);
  if (st != SC_OK) return SC_NRC_REQUEST_OUT_OF_RANGE;
  d->field_cfg = fc;
  d->routine_rid = rid;
  d->routine_committed = 0;
  return SC_NRC_POSITIVE_RESPONSE;
}

/* Start storing an accepted routine result. */
static sc_nrc_t sc_dev_commit_start(sc_device_t *d) {
  sc_field_bias_t fb;
  if (sc_field_to_bias(&d->field, &fb) != SC_OK) return SC_NRC_CONDITIONS_NOT_CORRECT;
  return sc_dev_field_write_start(d, &fb, SC_DEV_OP_COMMIT);
}

static sc_nrc_t sc_dev_routine(void *ctx, uint8_t sub, uint16_t rid, const uint8_t *opt,
                               size_t opt_len, uint8_t *out, size_t cap, size_t *out_len) {
  sc_device_t *d = (sc_device_t *)ctx;
  if (cap < SC_ROUTINE_RECORD_LEN) return SC_NRC_RESPONSE_TOO_LONG;
  if (rid != SC_RID_ZERO_RATE && rid != SC_RID_REVERSAL) return SC_NRC_REQUEST_OUT_OF_RANGE;
  switch (sub) {
    case SC_UDS_ROUTINE_START: {
      const sc_nrc_t nrc = sc_dev_routine_start(d, rid, opt, opt_len);
      if (nrc != SC_NRC_POSITIVE_RESPONSE) return nrc;
      break;
    }
    case SC_UDS_ROUTINE_STOP:
      if (opt_len != 0) return SC_NRC_INCORRECT_LENGTH;
      if (d->routine_rid != rid || !sc_dev_routine_running(d)) return SC_NRC_REQUEST_SEQUENCE_ERROR;
      sc_field_abort(&d->field);
      break;
    case SC_UDS_ROUTINE_RESULTS: {
      if (opt_len != 0) return SC_NRC_INCORRECT_LENGTH;
      if (d->routine_rid != rid) return SC_NRC_REQUEST_SEQUENCE_ERROR;
      const sc_field_state_t st = sc_field_state(&d->field);
      if (st == SC_FIELD_MEASURE) {
        if (d->op != SC_DEV_OP_NONE) return SC_NRC_CONDITIONS_NOT_CORRECT;
        /* Answer when this window ends (0x78 meanwhile): the tester learns the outcome of each
         * pose without polling, and can prompt the operator between poses. */
        d->op = SC_DEV_OP_RESULTS;
        d->op_started = 0;
        return SC_NRC_RESPONSE_PENDING;
      }
      if (st == SC_FIELD_DONE && !d->routine_committed) {
        if (d->op != SC_DEV_OP_NONE) return SC_NRC_CONDITIONS_NOT_CORRECT;
        return sc_dev_commit_start(d);
      }
      break;
    }
    default: return SC_NRC_SUBFUNCTION_NOT_SUPPORTED;
  }
  sc_dev_routine_record(d, out, out_len);
  return SC_NRC_POSITIVE_RESPONSE;
}

/* Runs the store's steps of the pending write; 0x78 while more remain. */
static sc_nrc_t sc_dev_step_store(sc_device_t *d) {
  for (uint32_t k = 0; k < SC_DEV_MAX_STEPS_PER_POLL; ++k) {
    int done = 0;
    const sc_status_t st = sc_store_step(&d->store, &done);
    if (st != SC_OK) {
      d->stats.store_errors++;
      return SC_NRC_GENERAL_PROGRAMMING_FAILURE;
    }
    if (done) return SC_NRC_POSITIVE_RESPONSE;
  }
  return SC_NRC_RESPONSE_PENDING;
}

static void sc_dev_apply_field(sc_device_t *d, const sc_field_bias_t *fb) {
  d->field_bias = *fb;
  d->field_stored = 1;
  if (d->comp_valid) sc_comp_set_field_bias(&d->comp, fb->bias_rad_s);
}

static sc_nrc_t sc_dev_poll_pending(void *ctx, uint8_t *out, size_t cap, size_t *out_len) {
  sc_device_t *d = (sc_device_t *)ctx;
  *out_len = 0;
  switch (d->op) {
    case SC_DEV_OP_IMAGE: {
      const sc_nrc_t nrc = sc_dev_step_store(d);
      if (nrc == SC_NRC_RESPONSE_PENDING) return nrc;
      d->op = SC_DEV_OP_NONE;
      if (nrc != SC_NRC_POSITIVE_RESPONSE) return nrc; /* old image still active */
      /* The new parameters change what a running routine measures: stop it. */
      if (sc_dev_routine_running(d)) sc_field_abort(&d->field);
      sc_dev_install(d);
      return SC_NRC_POSITIVE_RESPONSE;
    }
    case SC_DEV_OP_FIELD: {
      const sc_nrc_t nrc = sc_dev_step_store(d);
      if (nrc == SC_NRC_RESPONSE_PENDING) return nrc;
      d->op = SC_DEV_OP_NONE;
      if (nrc == SC_NRC_POSITIVE_RESPONSE) sc_dev_apply_field(d, &d->op_field);
      return nrc;
    }
    case SC_DEV_OP_RESULTS: {
      const sc_field_state_t st = sc_field_state(&d->field);
      if (st == SC_FIELD_MEASURE) return SC_NRC_RESPONSE_PENDING;
      d->op = SC_DEV_OP_NONE;
      if (st == SC_FIELD_DONE && !d->routine_committed) {
        const sc_nrc_t nrc = sc_dev_commit_start(d);
        if (nrc != SC_NRC_RESPONSE_PENDING) return nrc;
        return SC_NRC_RESPONSE_PENDING;
      }
      if (cap < SC_ROUTINE_RECORD_LEN) return SC_NRC_RESPONSE_TOO_LONG;
      sc_dev_routine_record(d, out, out_len);
      return SC_NRC_POSITIVE_RESPONSE;
    }
    case SC_DEV_OP_COMMIT: {
      const sc_nrc_t nrc = sc_dev_step_store(d);
      if (nrc == SC_NRC_RESPONSE_PENDING) return nrc;
      d->op = SC_DEV_OP_NONE;
      if (nrc != SC_NRC_POSITIVE_RESPONSE) return nrc;
      sc_dev_apply_field(d, &d->op_field);
      d->routine_committed = 1;
      if (cap < SC_ROUTINE_RECORD_LEN) return SC_NRC_RESPONSE_TOO_LONG;
      sc_dev_routine_record(d, out, out_len);
      return SC_NRC_POSITIVE_RESPONSE;
    }
    case SC_DEV_OP_SA: return SC_NRC_CONDITIONS_NOT_CORRECT; /* not a protocol operation */
    default: return SC_NRC_GENERAL_REJECT;                   /* nothing pending: a server bug */
  }
}

static sc_nrc_t sc_dev_ecu_reset(void *ctx, uint8_t type) {
  sc_device_t *d = (sc_device_t *)ctx;
  (void)type; /* hard and soft reset do the same here: the core has no hardware to reset */
  if (d->op != SC_DEV_OP_NONE) return SC_NRC_CONDITIONS_NOT_CORRECT; /* never tear a write */
  d->reset_pending = 1;
  return SC_NRC_POSITIVE_RESPONSE;
}

/* ---- transport glue ----------------------------------------------------------------------- */

static sc_status_t sc_dev_send_frame(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc) {
  sc_device_t *d = (sc_device_t *)ctx;
  return d->port->can_send(d->port->ctx, id, data, dlc);
}

static void sc_dev_on_rx(void *ctx, const uint8_t *msg, size_t len) {
  sc_device_t *d = (sc_device_t *)ctx;
  sc_uds_request(&d->uds, msg, len, sc_dev_now(d));
}

static sc_status_t sc_dev_uds_send(void *ctx, const uint8_t *msg, size_t len) {
  sc_device_t *d = (sc_device_t *)ctx;
  return sc_isotp_send(&d->isotp, msg, len, sc_dev_now(d));
}

/* (Re)start everything that a reset restarts; the SecurityAccess state is kept. */
static sc_status_t sc_dev_boot(sc_device_t *d) {
  const uint32_t now = sc_dev_now(d);
  d->comp_valid = 0;
  d->op = SC_DEV_OP_NONE;
  d->op_started = 0;
  d->reset_pending = 0;
  d->routine_rid = 0;
  d->routine_committed = 0;
  d->stream_mode = d->cfg.stream_mode;
  /* The sequence restarts at 0: mark it (sc/wire.h, SC_STREAM_FLAG_RESTART), so that a
   * receiver does not read the restart as a wrap. */
  d->stream_seq = 0;
  d->stream_epoch++;
  d->stream_restart_left = (uint8_t)SC_STREAM_RESTART_SETS;
  d->still_count = 0;
  {
    /* An idle routine: zero-filled state is SC_FIELD_IDLE. */
    uint8_t *p = (uint8_t *)&d->field;
    for (size_t i = 0; i < sizeof d->field; ++i) p[i] = 0;
  }
  sc_status_t st = sc_store_mount(&d->store, &d->port->flash);
  if (st == SC_ERR_ARG) return st; /* the flash geometry does not suit the store */
  /* SC_ERR_FLASH (unreadable flash): keep serving the protocol, reads report no image. */
  sc_dev_install(d);

  sc_isotp_config_t ic;
  ic.tx_id = d->cfg.can_response_id;
  ic.rx_id = d->cfg.can_request_id;
  ic.block_size = 0; /* 4095 bytes of RAM for a request: the sender never has to wait */
  ic.st_min = 0;
  ic.wft_max = SC_ISOTP_DEFAULT_WFT_MAX;
  ic.padding = 1;
  ic.rx_limit = 0;
  ic.n_bs_ms = 0;
  ic.n_cr_ms = 0;
  ic.send_frame = sc_dev_send_frame;
  ic.on_rx = sc_dev_on_rx;
  ic.on_tx_done = 0;
  ic.ctx = d;
  st = sc_isotp_init(&d->isotp, &ic);
  if (st != SC_OK) return st;

  sc_uds_config_t uc;
  uc.ops = &d->ops;
  uc.sa = &d->sa;
  uc.send = sc_dev_uds_send;
  uc.send_ctx = d;
  st = sc_uds_init(&d->uds, &uc, now);
  if (st != SC_OK) return st;

  sc_i2c_config_t tc;
  tc.ops = &d->ops;
  tc.sa = &d->sa;
  st = sc_i2c_init(&d->i2c, &tc, now);
  if (st != SC_OK) return st;
  return sc_dev_dcan_boot(d);
}

sc_status_t sc_device_init(sc_device_t *d, const sc_port_t *port, const sc_device_config_t *cfg) {
  if (d == 0 || port == 0 || cfg == 0 || port->now_ms == 0 || port->entropy == 0 ||
      port->can_send == 0 || port->flash.read == 0 || port->flash.erase == 0 ||
      port->flash.program == 0)
    return SC_ERR_ARG;
  if (cfg->sample_rate_hz < 1u || cfg->sample_rate_hz > 8000u || cfg->stream_mode > SC_STREAM_BOTH)
    return SC_ERR_ARG;
  if (cfg->can_request_id > 0x7FFu || cfg->can_response_id > 0x7FFu ||
      cfg->stream_base_id > 0x7FFu - (SC_STREAM_FRAMES - 1u) ||
      cfg->can_request_id == cfg->can_response_id)
    return SC_ERR_ARG;
  {
    uint8_t *p = (uint8_t *)d;
    for (size_t i = 0; i < sizeof *d; ++i) p[i] = 0;
  }
  d->port = port;
  d->cfg = *cfg;
  d->motion_hold = cfg->sample_rate_hz / 4u > 0u ? cfg->sample_rate_hz / 4u : 1u;
  d->ops.ctx = d;
  d->ops.dids = sc_dev_dids;
  d->ops.did_count = sizeof sc_dev_dids / sizeof sc_dev_dids[0];
  d->ops.rids = sc_dev_rids;
  d->ops.rid_count = sizeof sc_dev_rids / sizeof sc_dev_rids[0];
  d->ops.read_did = sc_dev_read_did;
  d->ops.write_did = sc_dev_write_did;
  d->ops.routine = sc_dev_routine;
  d->ops.poll_pending = sc_dev_poll_pending;
  d->ops.ecu_reset = sc_dev_ecu_reset;
  d->ops.session_changed = 0;
  /* An entropy failure now is not fatal: seeds are refused (0x22) until the source works. */
  const sc_status_t st =
      sc_sa_init(&d->sa, cfg->secret, port->entropy, port->ctx, port->now_ms(port->ctx));
  if (st == SC_ERR_ARG) return st;
  const sc_status_t bst = sc_dev_boot(d);
  /* Power-on: the failed-attempt counter from the store; > 0 starts the power-up delay
   * (sc/uds.h; an ECUReset keeps the RAM state instead, see sc_dev_boot). */
  sc_sa_power_up(&d->sa, sc_store_sa_failed(&d->store), port->now_ms(port->ctx));
  return bst;
}

void sc_device_can_rx(sc_device_t *d, uint32_t id, const uint8_t *data, uint8_t dlc) {
  if (d->reset_pending) return; /* the MCU is going down */
  if ((id & SC_CAN_ID_EXT) != 0u) {
    sc_dev_dcan_rx(d, id, data, dlc);
    return;
  }
  sc_isotp_on_frame(&d->isotp, id, data, dlc, sc_dev_now(d));
}

sc_status_t sc_device_i2c_write(sc_device_t *d, const uint8_t *data, size_t len) {
  if (d->reset_pending) return SC_ERR_BUSY;
  return sc_i2c_write(&d->i2c, data, len, sc_dev_now(d));
}

size_t sc_device_i2c_read(sc_device_t *d, uint8_t *out, size_t len) {
  if (d->reset_pending) return 0;
  return sc_i2c_read(&d->i2c, out, len, sc_dev_now(d));
}

static void sc_dev_stream_set(sc_device_t *d, const int32_t v[6], sc_q16_16_t temp, uint16_t seq,
                              uint8_t flags, uint8_t kind) {
  uint8_t fr[SC_STREAM_FRAMES][8];
  sc_stream_set_t set;
  for (unsigned i = 0; i < 6u; ++i) set.v[i] = v[i];
  set.temp_degc = temp;
  set.seq = seq;
  set.flags = flags;
  set.kind = kind;
  sc_stream_set_encode(&set, fr);
  for (unsigned k = 0; k < SC_STREAM_FRAMES; ++k) {
    if (d->port->can_send(d->port->ctx, d->cfg.stream_base_id + k, fr[k], 8u) == SC_OK)
      d->stats.stream_frames++;
    else
      d->stats.stream_drops++;
  }
}

void sc_device_sample(sc_device_t *d, const sc_raw_sample_t *raw) {
  d->stats.samples++;
  sc_comp_sample_t c;
  uint8_t flags = 0;
  if (d->comp_valid) {
    sc_comp_apply(&d->comp, raw, &c); /* overload detection included */
    flags = (uint8_t)(c.flags & (SC_FLAG_TEMP_CLAMPED | SC_FLAG_SATURATED));
    if ((c.flags & SC_FLAG_OVERLOAD) != 0u) flags |= SC_STREAM_FLAG_OVERLOAD;
    /* A saturated output or an overload (a shock) is not a still sample. */
    int moving = (c.flags & (SC_FLAG_SATURATED | SC_FLAG_OVERLOAD)) != 0u;
    for (unsigned i = 0; i < SC_AXES; ++i)
      if (c.gyr_rad_s[i] > SC_DEV_MOTION_RATE_Q22 || c.gyr_rad_s[i] < -SC_DEV_MOTION_RATE_Q22)
        moving = 1;
    if (moving)
      d->still_count = 0;
    else if (d->still_count < d->motion_hold)
      d->still_count++;
    if (sc_dev_routine_running(d)) sc_dev_feed_field(d, &c);
  } else {
    for (unsigned i = 0; i < SC_AXES; ++i) {
      c.acc_mps2[i] = 0;
      c.gyr_rad_s[i] = 0;
    }
    c.flags = 0;
    flags = SC_STREAM_FLAG_UNCALIBRATED;
    d->still_count = 0;
  }
  if (sc_dev_routine_running(d)) flags |= SC_STREAM_FLAG_ROUTINE;
  if (d->stream_restart_left > 0u) {
    flags |= SC_STREAM_FLAG_RESTART;
    d->stream_restart_left--;
  }
  flags |= (uint8_t)(((uint32_t)d->stream_epoch << SC_STREAM_EPOCH_SHIFT) & SC_STREAM_EPOCH_MASK);
  const uint16_t seq = d->stream_seq++;
  if (d->stream_mode == SC_STREAM_RAW || d->stream_mode == SC_STREAM_BOTH) {
    const int32_t v[6] = {raw->acc_lsb[0], raw->acc_lsb[1], raw->acc_lsb[2],
                          raw->gyr_lsb[0], raw->gyr_lsb[1], raw->gyr_lsb[2]};
    sc_dev_stream_set(d, v, raw->temp_degc, seq, flags, SC_STREAM_KIND_RAW);
  }
  if (d->stream_mode == SC_STREAM_COMP || d->stream_mode == SC_STREAM_BOTH) {
    const int32_t v[6] = {c.acc_mps2[0],  c.acc_mps2[1],  c.acc_mps2[2],
                          c.gyr_rad_s[0], c.gyr_rad_s[1], c.gyr_rad_s[2]};
    sc_dev_stream_set(d, v, raw->temp_degc, seq, flags, SC_STREAM_KIND_COMP);
  }
  if (d->comp_valid) sc_dev_dcan_sample(d, &c);
}

/* Keeps the store's copy of the SecurityAccess failed-attempt counter equal to the one in RAM
 * after every key check, so that a restart does not reset it. Runs when no other write is in
 * progress; the
 * record is a few flash program steps (one erase when the log sector is full), done within
 * one or two polls. The expiry of a delay restarts the counter in RAM only: the store keeps
 * the value of the last key checked, so a restart during the delay starts it again. */
static void sc_dev_persist_sa(sc_device_t *d) {
  if (d->op == SC_DEV_OP_SA) {
    const sc_nrc_t nrc = sc_dev_step_store(d);
    if (nrc == SC_NRC_RESPONSE_PENDING) return;
    d->op = SC_DEV_OP_NONE;
    if (nrc != SC_NRC_POSITIVE_RESPONSE) d->sa.changed = 1; /* retry at the next poll */
    return;
  }
  if (!d->sa.changed || d->op != SC_DEV_OP_NONE) return;
  sc_store_status_t ss;
  sc_store_status(&d->store, &ss);
  if (ss.op != SC_STORE_OP_NONE) return;
  d->sa.changed = 0;
  if (sc_store_sa_failed(&d->store) == d->sa.failed) return;
  if (sc_store_sa_write_start(&d->store, d->sa.failed) != SC_OK) {
    d->stats.store_errors++;
    return;
  }
  d->op = SC_DEV_OP_SA;
  d->op_started = 1;
  const sc_nrc_t nrc = sc_dev_step_store(d);
  if (nrc == SC_NRC_RESPONSE_PENDING) return;
  d->op = SC_DEV_OP_NONE;
  if (nrc != SC_NRC_POSITIVE_RESPONSE) d->sa.changed = 1;
}

void sc_device_poll(sc_device_t *d) {
  const uint32_t now = sc_dev_now(d);
  sc_isotp_poll(&d->isotp, now);
  sc_uds_poll(&d->uds, now);
  sc_i2c_poll(&d->i2c, now);
  sc_dev_persist_sa(d);
  sc_dev_dcan_poll(d);
  /* The reset waits until the positive response has left the ISO-TP link, and until the
   * DroneCAN node has sent everything, the samples since its last RawIMU included. */
  if (d->reset_pending && !sc_isotp_tx_busy(&d->isotp) && !d->uds.out_queued) {
    sc_dev_dcan_flush(d);
    if (!sc_dev_dcan_idle(d)) return;
    d->stats.resets++;
    (void)sc_dev_boot(d);
  }
}

const sc_device_stats_t *sc_device_stats(const sc_device_t *d) { return &d->stats; }
