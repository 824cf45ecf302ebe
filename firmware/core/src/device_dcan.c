/* strapcal — the device as a DroneCAN node (sc/dronecan.h): its parameters, status, node info,
 * RawIMU and the zero-rate trigger. The parameter set and its rules are documented in
 * docs/protocol.md ("DroneCAN node").
 *
 * Nothing here writes what SecurityAccess protects on UDS: the parameter image (and so the
 * overload hold, the serial, the calibration id) is read-only over DroneCAN. Writable are the
 * node's own settings (node id, RawIMU rate: RAM until ExecuteOpcode SAVE stores them in the
 * field log, sc/store.h) and the zero-rate trigger, whose result is stored as the field bias
 * exactly as the UDS routine 0x0201 stores it (the same code: the device's routine handler).
 */
#include "device_dcan.h"

#include "sc/crc32c.h"
#include "sc/version.h"

#if defined(SC_FW_DRONECAN) && SC_FW_DRONECAN

enum {
  P_NODE_ID = 0,
  P_RAWIMU_HZ,
  P_OVERLOAD_HOLD,
  P_BIAS_X,
  P_BIAS_Y,
  P_BIAS_Z,
  P_FIELD_SOURCE,
  P_CAL_ID,
  P_SERIAL,
  P_IMAGE_CRC,
  P_ZERO_RATE,
  P_ZR_LAT,
  P_ZR_DURATION,
  P_COUNT
};

static const char *const sc_dcan_names[P_COUNT] = {"uavcan.node_id",
                                                   "imu.rawimu_rate_hz",
                                                   "comp.overload_hold_ms",
                                                   "field.bias_x_rad_s",
                                                   "field.bias_y_rad_s",
                                                   "field.bias_z_rad_s",
                                                   "field.source",
                                                   "image.cal_id",
                                                   "image.serial",
                                                   "image.crc32c",
                                                   "field.zero_rate",
                                                   "field.zero_rate_lat_udeg",
                                                   "field.zero_rate_duration_s"};

#define SC_DCAN_ZR_DURATION_DEFAULT_S 10u

static uint32_t sc_dd_now(void *ctx) {
  const sc_device_t *d = (const sc_device_t *)ctx;
  return d->port->now_ms(d->port->ctx);
}

static sc_status_t sc_dd_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc) {
  const sc_device_t *d = (const sc_device_t *)ctx;
  return d->port->can_send(d->port->ctx, id, data, dlc);
}

static int sc_dd_routine_running(const sc_device_t *d) {
  const sc_field_state_t st = sc_field_state(&d->field);
  return d->routine_rid != 0 && (st == SC_FIELD_MEASURE || st == SC_FIELD_ROTATE);
}

static void sc_dd_status(void *ctx, sc_dcan_node_status_t *st) {
  const sc_device_t *d = (const sc_device_t *)ctx;
  const int overload = d->comp_valid && d->comp.hold_left > 0u;
  const int routine = sc_dd_routine_running(d) || d->dcan_zr != 0u;
  st->health = !d->comp_valid ? SC_DCAN_HEALTH_ERROR
               : overload     ? SC_DCAN_HEALTH_WARNING
                              : SC_DCAN_HEALTH_OK;
  st->mode = routine ? SC_DCAN_MODE_MAINTENANCE : SC_DCAN_MODE_OPERATIONAL;
  st->sub_mode = 0;
  uint16_t v = 0;
  if (d->comp_valid) v |= SC_DEVICE_ST_IMAGE_VALID;
  if (d->field_stored) v |= SC_DEVICE_ST_FIELD_STORED;
  if (routine) v |= SC_DEVICE_ST_ROUTINE;
  if (d->still_count < d->motion_hold) v |= SC_DEVICE_ST_MOVING;
  if (overload) v |= 0x100u;
  st->vendor_status = v;
}

/* CRC-32C of the active parameter image, 0 when none is stored. */
static uint32_t sc_dd_image_crc(sc_device_t *d) {
  uint8_t img[SC_IMAGE_MAX_SIZE];
  uint32_t len = 0;
  if (sc_store_image_read(&d->store, img, sizeof img, &len) != SC_OK) return 0u;
  return sc_crc32c(img, len);
}

static void sc_dd_info(void *ctx, sc_dcan_node_info_t *info) {
  sc_device_t *d = (sc_device_t *)ctx;
  static const char name[] = "org.strapcal.imu";
  info->sw_major = (uint8_t)SC_FW_VERSION_MAJOR;
  info->sw_minor = (uint8_t)SC_FW_VERSION_MINOR;
  info->sw_flags = 2u; /* image_crc: of the parameter image; no VCS commit in the firmware */
  info->vcs_commit = 0;
  info->image_crc = sc_dd_image_crc(d);
  info->hw_major = 1;
  info->hw_minor = 0;
  for (unsigned i = 0; i < 16u; ++i) info->unique_id[i] = d->cfg.unique_id[i];
  for (unsigned i = 0; i < sizeof name; ++i) info->name[i] = name[i];
}

static void sc_dd_int(sc_dcan_value_t *v, int64_t x) {
  v->kind = SC_DCAN_VAL_INT;
  v->i = x;
}

static uint16_t sc_dd_rate_hz(const sc_device_t *d) {
  return d->dcan_div == 0u ? 0u : (uint16_t)(d->cfg.sample_rate_hz / d->dcan_div);
}

static void sc_dd_param_get(void *ctx, uint16_t index, sc_dcan_getset_resp_t *r) {
  sc_device_t *d = (sc_device_t *)ctx;
  r->name_len = 0;
  r->value.kind = r->def.kind = r->max.kind = r->min.kind = SC_DCAN_VAL_EMPTY;
  if (index >= P_COUNT) return;
  const char *nm = sc_dcan_names[index];
  while (nm[r->name_len] != '\0') {
    r->name[r->name_len] = (uint8_t)nm[r->name_len];
    r->name_len++;
  }
  switch (index) {
    case P_NODE_ID:
      sc_dd_int(&r->value, d->dcan_node_id);
      sc_dd_int(&r->def, d->cfg.dcan_node_id);
      sc_dd_int(&r->min, 0);
      sc_dd_int(&r->max, 125);
      return;
    case P_RAWIMU_HZ:
      sc_dd_int(&r->value, sc_dd_rate_hz(d));
      sc_dd_int(&r->def, d->cfg.dcan_rawimu_hz);
      sc_dd_int(&r->min, 0);
      sc_dd_int(&r->max, d->cfg.sample_rate_hz);
      return;
    case P_OVERLOAD_HOLD:
      sc_dd_int(&r->value, d->comp_valid ? (int64_t)d->comp.hold_samples * 1000 /
                                               (int64_t)d->cfg.sample_rate_hz
                                         : 0);
      return;
    case P_BIAS_X:
    case P_BIAS_Y:
    case P_BIAS_Z:
      r->value.kind = SC_DCAN_VAL_REAL;
      r->value.f32 = sc_dcan_f32_bits(d->field_bias.bias_rad_s[index - P_BIAS_X], 1u, 22u);
      return;
    case P_FIELD_SOURCE: sc_dd_int(&r->value, d->field_bias.source); return;
    case P_CAL_ID: sc_dd_int(&r->value, d->comp_valid ? d->comp.cal.cal_id : 0u); return;
    case P_SERIAL:
      r->value.kind = SC_DCAN_VAL_STRING;
      r->value.str_len = 0;
      while (d->comp_valid && r->value.str_len < SC_SERIAL_LEN &&
             d->comp.cal.serial[r->value.str_len] != '\0') {
        r->value.str[r->value.str_len] = (uint8_t)d->comp.cal.serial[r->value.str_len];
        r->value.str_len++;
      }
      return;
    case P_IMAGE_CRC: sc_dd_int(&r->value, sc_dd_image_crc(d)); return;
    case P_ZERO_RATE:
      r->value.kind = r->def.kind = SC_DCAN_VAL_BOOL;
      r->value.i = d->dcan_zr != 0u;
      r->def.i = 0;
      return;
    case P_ZR_LAT:
      sc_dd_int(&r->value, d->dcan_zr_lat_udeg);
      sc_dd_int(&r->def, 0);
      sc_dd_int(&r->min, -90000000);
      sc_dd_int(&r->max, 90000000);
      return;
    default: /* P_ZR_DURATION */
      sc_dd_int(&r->value, d->dcan_zr_duration_s);
      sc_dd_int(&r->def, SC_DCAN_ZR_DURATION_DEFAULT_S);
      sc_dd_int(&r->min, 1);
      sc_dd_int(&r->max, 3600);
      return;
  }
}

/* Start the zero-rate routine through the device's own routine handler (the UDS path). */
static int sc_dd_zero_rate_start(sc_device_t *d) {
  if (d->dcan_zr != 0u) return 1;
  sc_routine_opt_t o;
  o.lat_udeg = d->dcan_zr_lat_udeg;
  o.duration_s = d->dcan_zr_duration_s;
  o.positions = 1;
  uint8_t opt[SC_ROUTINE_REV_OPT_LEN], out[SC_ROUTINE_RECORD_LEN];
  size_t opt_len = 0, out_len = 0;
  if (sc_routine_opt_encode(&o, 0, opt, sizeof opt, &opt_len) != SC_OK) return 1;
  if (d->ops.routine(d, SC_UDS_ROUTINE_START, SC_RID_ZERO_RATE, opt, opt_len, out, sizeof out,
                     &out_len) != SC_NRC_POSITIVE_RESPONSE)
    return 1;
  d->dcan_zr = 1;
  return 0;
}

static int sc_dd_param_set(void *ctx, uint16_t index, const sc_dcan_value_t *v) {
  sc_device_t *d = (sc_device_t *)ctx;
  const int is_int = v->kind == SC_DCAN_VAL_INT;
  switch (index) {
    case P_NODE_ID:
      if (!is_int || v->i < 0 || v->i > 125) return 1;
      d->dcan_node_id = (uint8_t)v->i;
      return 0;
    case P_RAWIMU_HZ: {
      if (!is_int || v->i < 0 || v->i > (int64_t)d->cfg.sample_rate_hz) return 1;
      uint32_t div = 0;
      if (v->i > 0) div = (d->cfg.sample_rate_hz + (uint32_t)v->i / 2u) / (uint32_t)v->i;
      if (v->i > 0 && div > SC_DEV_DCAN_CFG_DIV_MASK) return 1;
      d->dcan_div = (uint8_t)div;
      d->dcan_count = 0;
      for (unsigned i = 0; i < 6u; ++i) d->dcan_sum[i] = 0;
      return 0;
    }
    case P_ZERO_RATE:
      if (v->kind != SC_DCAN_VAL_BOOL && !is_int) return 1;
      return v->i != 0 ? sc_dd_zero_rate_start(d) : 1; /* cleared by the device, not by a set */
    case P_ZR_LAT:
      if (!is_int || v->i < -90000000 || v->i > 90000000) return 1;
      d->dcan_zr_lat_udeg = (int32_t)v->i;
      return 0;
    case P_ZR_DURATION:
      if (!is_int || v->i < 1 || v->i > 3600) return 1;
      d->dcan_zr_duration_s = (uint16_t)v->i;
      return 0;
    default: return 1; /* read-only: the image, the field bias */
  }
}

/* SAVE (0) stores the node settings, ERASE (1) stores "never set" (the build's defaults at the
 * next restart). Blocking: a field-log record, a few flash programs (one erase when full). */
static int sc_dd_opcode(void *ctx, uint8_t opcode) {
  sc_device_t *d = (sc_device_t *)ctx;
  if (opcode > 1u || d->op != SC_DEV_OP_NONE) return 0;
  const uint16_t word =
      opcode == 1u ? 0u
                   : (uint16_t)(SC_DEV_DCAN_CFG_SET | (d->dcan_node_id & SC_DEV_DCAN_CFG_ID_MASK) |
                                (uint16_t)((unsigned)d->dcan_div << SC_DEV_DCAN_CFG_DIV_SHIFT));
  if (sc_store_node_write_start(&d->store, word) != SC_OK) return 0;
  for (;;) {
    int done = 0;
    if (sc_store_step(&d->store, &done) != SC_OK) {
      d->stats.store_errors++;
      return 0;
    }
    if (done) return 1;
  }
}

static void sc_dd_restart(void *ctx) { ((sc_device_t *)ctx)->dcan_restart = 1; }

sc_status_t sc_dev_dcan_boot(sc_device_t *d) {
  d->dcan_on = 0;
  d->dcan_zr = 0;
  d->dcan_restart = 0;
  d->dcan_count = 0;
  for (unsigned i = 0; i < 6u; ++i) d->dcan_sum[i] = 0;
  d->dcan_zr_lat_udeg = 0;
  d->dcan_zr_duration_s = SC_DCAN_ZR_DURATION_DEFAULT_S;
  if (!d->cfg.dcan_enable) return SC_OK;
  const uint16_t word = sc_store_node_cfg(&d->store);
  if ((word & SC_DEV_DCAN_CFG_SET) != 0u) {
    d->dcan_node_id = (uint8_t)(word & SC_DEV_DCAN_CFG_ID_MASK);
    d->dcan_div = (uint8_t)((word >> SC_DEV_DCAN_CFG_DIV_SHIFT) & SC_DEV_DCAN_CFG_DIV_MASK);
  } else {
    const uint32_t hz = d->cfg.dcan_rawimu_hz;
    uint32_t div = hz == 0u ? 0u : (d->cfg.sample_rate_hz + hz / 2u) / hz;
    if (hz != 0u && div == 0u) div = 1u;
    d->dcan_node_id = d->cfg.dcan_node_id;
    d->dcan_div = (uint8_t)(div > SC_DEV_DCAN_CFG_DIV_MASK ? SC_DEV_DCAN_CFG_DIV_MASK : div);
  }
  if (d->dcan_node_id > 125u) d->dcan_node_id = 0;
  sc_dcan_app_t app = {d,
                       sc_dd_send,
                       sc_dd_now,
                       sc_dd_status,
                       sc_dd_info,
                       sc_dd_param_get,
                       sc_dd_param_set,
                       sc_dd_opcode,
                       sc_dd_restart,
                       0,
                       0};
  sc_dcan_node_config_t nc;
  nc.node_id = d->dcan_node_id;
  for (unsigned i = 0; i < 16u; ++i) nc.unique_id[i] = d->cfg.unique_id[i];
  nc.priority_status = 16;
  nc.priority_rawimu = 8;
  const sc_status_t st = sc_dcan_node_init(&d->dcan, &app, &nc);
  if (st == SC_OK) d->dcan_on = 1;
  return st;
}

void sc_dev_dcan_rx(sc_device_t *d, uint32_t id, const uint8_t *data, uint8_t dlc) {
  if (d->dcan_on) sc_dcan_node_on_frame(&d->dcan, id, data, dlc);
}

/* The zero-rate trigger's result is stored as the UDS routine's is: RESULTS, then the commit. */
static void sc_dd_zero_rate_poll(sc_device_t *d) {
  uint8_t out[SC_ROUTINE_RECORD_LEN];
  size_t out_len = 0;
  if (d->dcan_zr == 1u) {
    if (sc_dd_routine_running(d)) return;
    if (sc_field_state(&d->field) != SC_FIELD_DONE || d->routine_committed ||
        d->routine_rid != SC_RID_ZERO_RATE) {
      d->dcan_zr = 0; /* rejected, aborted, or taken over over UDS */
      return;
    }
    if (d->op != SC_DEV_OP_NONE) return;
    const sc_nrc_t nrc = d->ops.routine(d, SC_UDS_ROUTINE_RESULTS, SC_RID_ZERO_RATE, 0, 0, out,
                                        sizeof out, &out_len);
    d->dcan_zr = nrc == SC_NRC_RESPONSE_PENDING ? 2u : 0u;
    return;
  }
  if (d->dcan_zr == 2u &&
      d->ops.poll_pending(d, out, sizeof out, &out_len) != SC_NRC_RESPONSE_PENDING)
    d->dcan_zr = 0;
}

void sc_dev_dcan_poll(sc_device_t *d) {
  if (!d->dcan_on) return;
  sc_dcan_node_poll(&d->dcan);
  if (d->dcan_zr != 0u) sc_dd_zero_rate_poll(d);
  if (d->dcan_restart && d->op == SC_DEV_OP_NONE) {
    d->dcan_restart = 0;
    d->reset_pending = 1;
  }
}

int sc_dev_dcan_idle(const sc_device_t *d) { return !d->dcan_on || sc_dcan_node_idle(&d->dcan); }

/* One RawIMU of the dcan_count samples summed, the latest in dcan_last; the sums restart. */
static void sc_dd_publish(sc_device_t *d) {
  const uint32_t hz = d->cfg.sample_rate_hz;
  sc_dcan_rawimu_t m;
  /* The sensor's sample clock since power-on: the time of this (the latest) sample. */
  m.timestamp_us = (uint64_t)(d->stats.samples - 1u) * 1000000u / hz;
  m.interval_f32 = sc_dcan_f32_bits(d->dcan_count, hz, 0u);
  for (unsigned i = 0; i < SC_AXES; ++i) {
    m.acc_latest_f16[i] = sc_dcan_f16_from_f32(sc_dcan_f32_bits(d->dcan_last[i], 1u, 20u));
    m.rate_latest_f16[i] = sc_dcan_f16_from_f32(sc_dcan_f32_bits(d->dcan_last[3u + i], 1u, 22u));
    m.acc_integral_f32[i] = sc_dcan_f32_bits(d->dcan_sum[i], hz, 20u);
    m.rate_integral_f32[i] = sc_dcan_f32_bits(d->dcan_sum[3u + i], hz, 22u);
    d->dcan_sum[i] = 0;
    d->dcan_sum[3u + i] = 0;
  }
  d->dcan_count = 0;
  (void)sc_dcan_node_publish_rawimu(&d->dcan, &m); /* a full queue drops this one (counted) */
}

void sc_dev_dcan_sample(sc_device_t *d, const sc_comp_sample_t *c) {
  if (!d->dcan_on || d->dcan_div == 0u || sc_dcan_node_id(&d->dcan) == 0u) return;
  for (unsigned i = 0; i < SC_AXES; ++i) {
    d->dcan_sum[i] += c->acc_mps2[i];
    d->dcan_sum[3u + i] += c->gyr_rad_s[i];
    d->dcan_last[i] = c->acc_mps2[i];
    d->dcan_last[3u + i] = c->gyr_rad_s[i];
  }
  if (++d->dcan_count >= d->dcan_div) sc_dd_publish(d);
}

void sc_dev_dcan_flush(sc_device_t *d) {
  if (d->dcan_on && d->dcan_count > 0u && sc_dcan_node_id(&d->dcan) != 0u) sc_dd_publish(d);
}

#else /* built without the node (SC_FW_DRONECAN off): nothing of it is linked */

sc_status_t sc_dev_dcan_boot(sc_device_t *d) {
  d->dcan_on = 0;
  return d->cfg.dcan_enable ? SC_ERR_UNSUPPORTED : SC_OK;
}
void sc_dev_dcan_rx(sc_device_t *d, uint32_t id, const uint8_t *data, uint8_t dlc) {
  (void)d;
  (void)id;
  (void)data;
  (void)dlc;
}
void sc_dev_dcan_poll(sc_device_t *d) { (void)d; }
void sc_dev_dcan_sample(sc_device_t *d, const sc_comp_sample_t *c) {
  (void)d;
  (void)c;
}
void sc_dev_dcan_flush(sc_device_t *d) { (void)d; }
int sc_dev_dcan_idle(const sc_device_t *d) {
  (void)d;
  return 1;
}

#endif
