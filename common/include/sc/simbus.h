/* strapcal — the simulator bus: CAN frames and I2C transactions between the device simulator
 * (strapcal-device, firmware/port/linux) and host clients (strapcal sim:PATH / sim-i2c:PATH), on
 * a machine without CAN or I2C hardware. Description with examples: docs/protocol.md, section
 * "Device simulator bus and sample stream".
 *
 * Transport: an AF_UNIX SOCK_SEQPACKET socket; the device listens at PATH, every connected
 * client is one node on the bus. SEQPACKET keeps message boundaries and order, so one packet is
 * exactly one message below and nothing is ever split or merged. Multi-byte fields are
 * little-endian.
 *
 *   CAN frame, both directions, SC_SIMBUS_CAN_LEN bytes:
 *     0  type   SC_SIMBUS_CAN (0x01)
 *     1  id     uint32, 11-bit identifier (bits 11..31 zero)
 *     5  dlc    0..8
 *     6  data   8 bytes, bytes past dlc are zero and ignored
 *   A frame sent by one node reaches every other node that listens for its identifier (the
 *   device relays clients' frames to the other clients), as on a real bus; a node never
 *   receives its own frames. A node whose socket is full misses the frame (counted by the
 *   device), as a CAN controller whose receive FIFO overflowed: it is not disconnected.
 *
 *   Listen, client -> device, 1 + 8 k bytes (k = 0..SC_SIMBUS_MAX_FILTERS):
 *     0  type   SC_SIMBUS_LISTEN (0x03)
 *     1  k filters {first id u32, count u32}: receive identifiers first..first+count-1;
 *        k = 0: every identifier. Replaces the client's previous filters. A client that never
 *        sent this receives no CAN frames (an I2C-only client, a pure sender).
 *
 *   I2C transaction request, client -> device, 4 + wlen bytes:
 *     0  type   SC_SIMBUS_I2C_XFER (0x02)
 *     1  addr   7-bit target address
 *     2  wlen   bytes written (0..SC_SIMBUS_I2C_MAX_WRITE), the first is the register/command
 *     3  rlen   bytes read after a repeated START (0..SC_SIMBUS_I2C_MAX_READ)
 *     4  wdata  wlen bytes
 *   I2C transaction reply, device -> that client only, 2 + rlen bytes:
 *     0  type   SC_SIMBUS_I2C_REPLY (0x82)
 *     1  status SC_SIMBUS_I2C_ACK, or SC_SIMBUS_I2C_NACK_ADDR (no target at addr), or
 *               SC_SIMBUS_I2C_NACK_DATA (the target refused a written byte)
 *     2  rdata  rlen bytes (present only with ACK)
 *   This is the shape of an SMBus "I2C block" write (wlen = 1 + n, rlen = 0) and read (wlen = 1,
 *   rlen = n), n <= 32, the only transfers the host's I2C backend issues.
 */
#ifndef SC_SIMBUS_H
#define SC_SIMBUS_H

#define SC_SIMBUS_CAN 0x01u
#define SC_SIMBUS_I2C_XFER 0x02u
#define SC_SIMBUS_I2C_REPLY 0x82u
#define SC_SIMBUS_LISTEN 0x03u
#define SC_SIMBUS_MAX_FILTERS 4u
#define SC_SIMBUS_CAN_LEN 14u
#define SC_SIMBUS_I2C_MAX_WRITE 33u
#define SC_SIMBUS_I2C_MAX_READ 32u
#define SC_SIMBUS_MAX_PACKET 64u

#define SC_SIMBUS_I2C_ACK 0x00u
#define SC_SIMBUS_I2C_NACK_ADDR 0x01u
#define SC_SIMBUS_I2C_NACK_DATA 0x02u

#endif /* SC_SIMBUS_H */
