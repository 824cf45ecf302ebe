/* strapcal — the device core: everything the sensor's firmware does, without an OS.
 *
 * sc_device_t owns the compensation (sc/comp.h), the parameter store (sc/store.h), the in-field
 * routines (sc/field.h), the UDS server (sc/uds.h) on its own ISO-TP link (sc/isotp.h), the I2C
 * target (sc/i2c_target.h) and the periodic sample stream. It reaches hardware only through the
 * port table (sc/port.h). A port (firmware/port/linux: the device simulator; firmware/port/
 * cortex-m4) does four things:
 *   - sc_device_init once, with its port table;
 *   - sc_device_can_rx for every received CAN frame, sc_device_i2c_write / _read for every I2C
 *     transaction addressed to the sensor;
 *   - sc_device_sample for every sample of the sensor (the sample clock drives the stream);
 *   - sc_device_poll every millisecond or so (protocol timers, flash steps, resets).
 * All calls come from one thread of execution (or with interrupts masked around them).
 *
 * DIDs, routine records, the status layout and the stream frames are documented in
 * docs/protocol.md ("Device simulator bus and sample stream"). RAM: ~19 KiB, dominated by the
 * 4095-byte message buffers of ISO-TP (2), UDS (1) and the I2C window (1).
 */
#ifndef SC_DEVICE_H
#define SC_DEVICE_H

#include <stddef.h>
#include <stdint.h>

#include "sc/comp.h"
#include "sc/dronecan.h"
#include "sc/field.h"
#include "sc/i2c_target.h"
#include "sc/isotp.h"
#include "sc/port.h"
#include "sc/protocol.h"
#include "sc/status.h"
#include "sc/store.h"
#include "sc/uds.h"
#include "sc/wire.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The DIDs' records, the routine records, the stream frames and their constants (SC_STREAM_*,
 * SC_DEVICE_ST_*, SC_ROUTINE_*) are defined once, for the device and the host, in sc/wire.h. */

typedef struct {
  uint32_t can_request_id;  /* tester -> device (ISO-TP rx) */
  uint32_t can_response_id; /* device -> tester (ISO-TP tx) */
  uint32_t stream_base_id;  /* SC_STREAM_FRAMES identifiers from here */
  uint8_t stream_mode;      /* SC_STREAM_* at boot */
  uint32_t sample_rate_hz;  /* the sensor's output rate, 1..8000 */
  uint8_t secret[SC_UDS_SECRET_LEN];
  /* Noise model of the sensor, for the gates of the in-field routines (units and formats of
   * sc_field_config_t); 0 = the sc_field_config_default value. */
  sc_q8_24_t gyr_density_rad_s;          /* white rate noise, (rad/s)/sqrt(Hz) */
  sc_q8_24_t gyr_bias_instability_rad_s; /* rad/s */
  sc_q10_22_t acc_density_mps2;          /* (m/s^2)/sqrt(Hz) */
  sc_q10_22_t acc_bias_instability_mps2; /* m/s^2 */
  /* DroneCAN node (sc/dronecan.h, docs/protocol.md "DroneCAN node"): on when dcan_enable;
   * the node id and RawIMU rate until a GetSet + ExecuteOpcode SAVE stores others (0 = dynamic
   * allocation; 0 Hz = no RawIMU); unique_id is the hardware unique id (allocation, GetNodeInfo).
   */
  uint8_t dcan_enable;
  uint8_t dcan_node_id;
  uint16_t dcan_rawimu_hz;
  uint8_t unique_id[16];
} sc_device_config_t;

/* Defaults: 0x7E0 / 0x7E8, stream at 0x180 compensated, 200 Hz, secret all zero (set it),
 * the routines' default noise model. */
void sc_device_config_default(sc_device_config_t *cfg);

typedef enum {
  SC_DEV_OP_NONE = 0,
  SC_DEV_OP_IMAGE = 1,   /* image write in progress (0x78) */
  SC_DEV_OP_FIELD = 2,   /* field-bias DID write in progress */
  SC_DEV_OP_RESULTS = 3, /* routine results requested while measuring */
  SC_DEV_OP_COMMIT = 4,  /* routine result being stored */
  SC_DEV_OP_SA = 5       /* SecurityAccess failed-attempt counter being stored */
} sc_device_op_t;

typedef struct {
  uint32_t samples;
  uint32_t stream_frames;
  uint32_t stream_drops;    /* stream frames refused by can_send */
  uint32_t resets;          /* ECU resets performed since power-on */
  uint32_t image_rejects;   /* image writes refused (0x31) */
  uint32_t install_refused; /* stored images the compensation refused (since power-on) */
  uint32_t store_errors;
} sc_device_stats_t;

/* All fields private. */
typedef struct {
  const sc_port_t *port;
  sc_device_config_t cfg;
  sc_device_stats_t stats;
  sc_store_t store;
  sc_comp_t comp;
  uint8_t comp_valid;
  sc_field_bias_t field_bias;
  uint8_t field_stored;
  sc_field_t field;
  sc_field_config_t field_cfg;
  uint16_t routine_rid; /* 0 = none started since boot */
  uint8_t routine_committed;
  uint8_t stream_mode;
  uint16_t stream_seq;
  uint16_t stream_epoch;       /* (re)starts of the stream since power-on (sc/wire.h) */
  uint8_t stream_restart_left; /* sets still to carry SC_STREAM_FLAG_RESTART */
  uint8_t stored_in_use;       /* the store's active image is the compensation's */
  /* motion detector: |rate| above the threshold in the last motion_hold samples */
  uint32_t motion_hold;
  uint32_t still_count;
  /* pending operation (one per device) */
  uint8_t op;         /* sc_device_op_t */
  uint8_t op_started; /* store write started */
  sc_field_bias_t op_field;
  /* ECU reset requested, performed when the response has left */
  uint8_t reset_pending;
  sc_sa_t sa;
  sc_uds_ops_t ops;
  sc_uds_server_t uds;
  sc_isotp_t isotp;
  sc_i2c_target_t i2c;
  /* DroneCAN (device_dcan.c) */
  sc_dcan_node_t dcan;
  int64_t dcan_sum[6];  /* acc (Q12.20), gyr (Q10.22) */
  uint32_t dcan_count;  /* samples in the RawIMU sums */
  int32_t dcan_last[6]; /* the latest compensated sample: acc (Q12.20), gyr (Q10.22) */
  int32_t dcan_zr_lat_udeg;
  uint16_t dcan_zr_duration_s;
  uint8_t dcan_on;
  uint8_t dcan_node_id; /* the parameter (takes effect at the next restart) */
  uint8_t dcan_div;     /* RawIMU every dcan_div samples; 0 = off */
  uint8_t dcan_zr;      /* zero-rate trigger: 1 started, 2 result being stored */
  uint8_t dcan_restart; /* RestartNode accepted: reset once no write is in progress */
} sc_device_t;

/* Initialise: mount the store, install the stored image (if one is valid) and field bias,
 * start the UDS server, the ISO-TP link and the I2C target. SC_ERR_ARG for a bad config or
 * port; otherwise SC_OK even without a stored image (the device then serves the protocol, so
 * that an image can be written, and streams uncalibrated samples). */
sc_status_t sc_device_init(sc_device_t *d, const sc_port_t *port, const sc_device_config_t *cfg);

/* One received CAN frame (any identifier; a 29-bit one with SC_CAN_ID_EXT, sc/port.h). */
void sc_device_can_rx(sc_device_t *d, uint32_t id, const uint8_t *data, uint8_t dlc);

/* One I2C write transaction [reg][data...] (1..33 bytes): SC_OK = ACK, else NACK. */
sc_status_t sc_device_i2c_write(sc_device_t *d, const uint8_t *data, size_t len);
/* One I2C read of len (1..32) bytes from the register last addressed: bytes delivered, 0 = NACK.
 */
size_t sc_device_i2c_read(sc_device_t *d, uint8_t *out, size_t len);

/* One sensor sample: compensate, feed a running routine, stream. */
void sc_device_sample(sc_device_t *d, const sc_raw_sample_t *raw);

/* Timers, flash steps and a requested reset. */
void sc_device_poll(sc_device_t *d);

/* The device's counters (samples, stream frames, resets, refused images, store errors): zeroed
 * by sc_device_init, i.e. at power-on, kept across ECUReset, and they only grow. For ports and
 * tests. */
const sc_device_stats_t *sc_device_stats(const sc_device_t *d);

#ifdef __cplusplus
}
#endif

#endif /* SC_DEVICE_H */
