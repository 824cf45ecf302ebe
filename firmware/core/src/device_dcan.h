/* strapcal — the device's DroneCAN glue (device_dcan.c), called by device.c only. */
#ifndef SC_DEVICE_DCAN_H
#define SC_DEVICE_DCAN_H

#include "sc/device.h"

/* The node settings word in the store (sc_store_node_cfg): set flag, node id, RawIMU divisor. */
#define SC_DEV_DCAN_CFG_SET 0x8000u
#define SC_DEV_DCAN_CFG_ID_MASK 0x007Fu
#define SC_DEV_DCAN_CFG_DIV_SHIFT 7u
#define SC_DEV_DCAN_CFG_DIV_MASK 0xFFu

/* At every (re)boot, after the store is mounted: the node from the stored settings. */
sc_status_t sc_dev_dcan_boot(sc_device_t *d);
void sc_dev_dcan_rx(sc_device_t *d, uint32_t id, const uint8_t *data, uint8_t dlc);
void sc_dev_dcan_poll(sc_device_t *d);
/* One compensated sample (only while an image is active). */
void sc_dev_dcan_sample(sc_device_t *d, const sc_comp_sample_t *c);
/* Before a reset: the samples since the last RawIMU leave as one shorter RawIMU (a restart
 * costs no sample); the reset then waits for sc_dev_dcan_idle. */
void sc_dev_dcan_flush(sc_device_t *d);
/* 1 when the node has nothing left to send (a restart may proceed). */
int sc_dev_dcan_idle(const sc_device_t *d);

#endif /* SC_DEVICE_DCAN_H */
