/* strapcal — identifiers of the parameter protocol, shared by the firmware server and the host
 * client. The full description (frame layouts, examples, the I2C register map) is in
 * docs/protocol.md; this header is the single source of the numbers.
 *
 * CAN: UDS (ISO 14229-1) over ISO-TP (ISO 15765-2), classic CAN, 11-bit normal addressing.
 */
#ifndef SC_PROTOCOL_H
#define SC_PROTOCOL_H

#ifdef __cplusplus
extern "C" {
#endif

/* Default CAN identifiers (configurable on both sides). */
#define SC_CAN_ID_REQUEST 0x7E0u  /* tester -> sensor (physical request) */
#define SC_CAN_ID_RESPONSE 0x7E8u /* sensor -> tester */
/* Periodic sample frames 0x180..0x183 (docs/protocol.md, "Sample stream"). */
#define SC_CAN_ID_STREAM_BASE 0x180u
#define SC_ISOTP_PAD_BYTE 0xCCu
#define SC_ISOTP_MAX_MSG 4095u

/* UDS service identifiers (ISO 14229-1 table 23). */
#define SC_UDS_SID_SESSION_CONTROL 0x10u
#define SC_UDS_SID_ECU_RESET 0x11u
#define SC_UDS_SID_READ_DID 0x22u
#define SC_UDS_SID_SECURITY_ACCESS 0x27u
#define SC_UDS_SID_WRITE_DID 0x2Eu
#define SC_UDS_SID_ROUTINE_CONTROL 0x31u
#define SC_UDS_SID_TESTER_PRESENT 0x3Eu
#define SC_UDS_POSITIVE_OFFSET 0x40u
#define SC_UDS_NEGATIVE_RESPONSE 0x7Fu
#define SC_UDS_SUPPRESS_POS_RSP 0x80u /* suppressPosRspMsgIndicationBit of the sub-function */

/* DiagnosticSessionControl sub-functions. */
#define SC_UDS_SESSION_DEFAULT 0x01u
#define SC_UDS_SESSION_PROGRAMMING 0x02u
#define SC_UDS_SESSION_EXTENDED 0x03u

/* ECUReset sub-functions. */
#define SC_UDS_RESET_HARD 0x01u
#define SC_UDS_RESET_SOFT 0x03u

/* SecurityAccess: level 1. Seed SC_UDS_SEED_LEN bytes; key = the first SC_UDS_KEY_LEN bytes of
 * HMAC-SHA256(device secret, seed); the device secret is SC_UDS_SECRET_LEN bytes. */
#define SC_UDS_SA_REQUEST_SEED 0x01u
#define SC_UDS_SA_SEND_KEY 0x02u
#define SC_UDS_SEED_LEN 16u
#define SC_UDS_KEY_LEN 16u
#define SC_UDS_SECRET_LEN 16u
#define SC_UDS_SA_MAX_ATTEMPTS 3u
#define SC_UDS_SA_LOCKOUT_MS 10000u

/* RoutineControl sub-functions. */
#define SC_UDS_ROUTINE_START 0x01u
#define SC_UDS_ROUTINE_STOP 0x02u
#define SC_UDS_ROUTINE_RESULTS 0x03u

/* Timing (ISO 14229-2): P2server 50 ms, P2*server 5000 ms, S3server 5000 ms. */
#define SC_UDS_P2_MS 50u
#define SC_UDS_P2_STAR_MS 5000u
#define SC_UDS_S3_MS 5000u

/* Data identifiers. F1xx: ISO 14229-1 annex C identification DIDs; FDxx: system supplier
 * specific range. */
#define SC_DID_SERIAL_NUMBER 0xF18Cu /* ECUSerialNumber: 16 bytes ASCII, NUL-padded (read) */
#define SC_DID_FW_VERSION 0xF195u    /* SystemSupplierECUSoftwareVersion: ASCII (read) */
#define SC_DID_PARAM_IMAGE 0xFD00u   /* the parameter image, SC_IMAGE_SIZE bytes (read/write) */
#define SC_DID_STATUS 0xFD01u        /* active status, docs/protocol.md (read) */
#define SC_DID_FIELD_BIAS 0xFD02u    /* 3 x int32 LE, Q10.22 rad/s (read/write) */
#define SC_DID_STREAM 0xFD03u        /* stream configuration, sc/wire.h (read/write) */

/* Routine identifiers (0x0200..0xDFFF: vehicle-manufacturer specific, ISO 14229-1 annex F). */
#define SC_RID_ZERO_RATE 0x0201u
#define SC_RID_REVERSAL 0x0202u

/* Negative response codes with their wire values (ISO 14229-1 annex A). */
typedef enum {
  SC_NRC_POSITIVE_RESPONSE = 0x00, /* annex A "positiveResponse": the request succeeded */
  SC_NRC_GENERAL_REJECT = 0x10,
  SC_NRC_SERVICE_NOT_SUPPORTED = 0x11,
  SC_NRC_SUBFUNCTION_NOT_SUPPORTED = 0x12,
  SC_NRC_INCORRECT_LENGTH = 0x13,
  SC_NRC_RESPONSE_TOO_LONG = 0x14,
  SC_NRC_BUSY_REPEAT_REQUEST = 0x21,
  SC_NRC_CONDITIONS_NOT_CORRECT = 0x22,
  SC_NRC_REQUEST_SEQUENCE_ERROR = 0x24,
  SC_NRC_REQUEST_OUT_OF_RANGE = 0x31,
  SC_NRC_SECURITY_ACCESS_DENIED = 0x33,
  SC_NRC_INVALID_KEY = 0x35,
  SC_NRC_EXCEEDED_ATTEMPTS = 0x36,
  SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED = 0x37,
  SC_NRC_GENERAL_PROGRAMMING_FAILURE = 0x72,
  SC_NRC_RESPONSE_PENDING = 0x78,
  SC_NRC_SUBFUNCTION_NOT_SUPPORTED_IN_SESSION = 0x7E,
  SC_NRC_SERVICE_NOT_SUPPORTED_IN_SESSION = 0x7F
} sc_nrc_t;

/* I2C target (docs/protocol.md, "I2C register map"). Every transaction is an SMBus I2C-block
 * transfer: a write is [reg][0..32 data bytes], a read is [reg] then 1..32 bytes. Multi-byte
 * fields are little-endian. Result codes are NRC wire values (sc_nrc_t): 0x00 done, 0x78 busy. */
#define SC_I2C_ADDR_DEFAULT 0x68u
#define SC_I2C_BLOCK_MAX 32u
#define SC_I2C_ID_LEN 24u    /* bytes of the ID register */
#define SC_I2C_STATUS_LEN 8u /* bytes of the STATUS register */
#define SC_I2C_MAP_VERSION 1u
#define SC_I2C_ID_MAGIC0 0x53u /* 'S' */
#define SC_I2C_ID_MAGIC1 0x43u /* 'C' */

#define SC_I2C_REG_ID 0x00u         /* RO 24: magic, map version, image version/size, serial */
#define SC_I2C_REG_FW_VERSION 0x01u /* RO <=32: ASCII firmware version (DID F195) */
#define SC_I2C_REG_STATUS 0x02u     /* RO 8: flags, last result, command, attempts, offset, len */
#define SC_I2C_REG_COMMAND 0x03u    /* WO 1..32: [command][arguments] */
#define SC_I2C_REG_SEED 0x04u       /* RO 16: the seed of the last REQUEST_SEED */
#define SC_I2C_REG_KEY 0x05u        /* WO 16: the key; checked on write */
#define SC_I2C_REG_WIN_OFFSET 0x06u /* RW 2: offset of the window into the buffer */
#define SC_I2C_REG_WIN_DATA 0x07u   /* RW <=32: buffer bytes at the offset, auto-increment */
#define SC_I2C_REG_RESULT 0x08u     /* RO <=32: [length][routine status record] */

#define SC_I2C_STATUS_UNLOCKED 0x01u
#define SC_I2C_STATUS_BUSY 0x02u
#define SC_I2C_STATUS_LOCKOUT 0x04u
#define SC_I2C_STATUS_SEED_VALID 0x08u

#define SC_I2C_CMD_REQUEST_SEED 0x01u /* no arguments */
#define SC_I2C_CMD_LOCK 0x02u         /* no arguments */
#define SC_I2C_CMD_LOAD_DID 0x10u     /* [did LE16]: read the DID into the buffer */
#define SC_I2C_CMD_COMMIT_DID 0x11u   /* [did LE16][len LE16]: write buffer[0..len) to the DID */
#define SC_I2C_CMD_CLEAR 0x12u        /* no arguments: buffer to 0xFF, length and offset 0 */
#define SC_I2C_CMD_ROUTINE 0x20u      /* [sub][rid LE16][option record <= 28 bytes] */
#define SC_I2C_CMD_RESET 0x30u        /* [reset type] */

#ifdef __cplusplus
}
#endif

#endif /* SC_PROTOCOL_H */
