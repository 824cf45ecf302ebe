/* strapcal — what the DroneCAN transport (dronecan.c) and node (dronecan_node.c) share; not
 * part of the public interface (sc/dronecan.h). */
#ifndef SC_DRONECAN_INT_H
#define SC_DRONECAN_INT_H

#include "sc/dronecan.h"

/* A complete transfer for the node: key holds src, service, request, dtid, tid. */
void sc_dcan_node_on_transfer(sc_dcan_node_t *n, const sc_dcan_rx_slot_t *key,
                              const uint8_t *payload, size_t len);
/* The signature of a data type the node wants to receive, 0 for any other. */
uint64_t sc_dcan_node_wants(const sc_dcan_node_t *n, uint8_t service, uint8_t request,
                            uint16_t dtid);
/* Flush the transmit queue and forget transfers that stopped arriving. */
void sc_dcan_transport_poll(sc_dcan_node_t *n, uint32_t now_ms);

#endif /* SC_DRONECAN_INT_H */
