/* strapcal — DroneCAN DSDL serialisation (sc/dronecan.h): the bit stream, float16/float32 from
 * fixed point without floating point, and the messages of the node. Layouts: the DroneCAN DSDL
 * (uavcan.protocol.*, uavcan.equipment.ahrs.RawIMU); golden vectors from the Python stack in
 * tests/data/dronecan_golden.txt.
 */
#include "sc/dronecan.h"

void sc_dcan_bits_init(sc_dcan_bits_t *b, uint8_t *buf, size_t cap_bytes) {
  b->buf = buf;
  b->rbuf = buf;
  b->cap_bits = cap_bytes * 8u;
  b->bit = 0;
  b->failed = 0;
}

void sc_dcan_bits_init_read(sc_dcan_bits_t *b, const uint8_t *in, size_t len_bytes) {
  b->buf = 0;
  b->rbuf = in;
  b->cap_bits = len_bytes * 8u;
  b->bit = 0;
  b->failed = 0;
}

size_t sc_dcan_bits_len(const sc_dcan_bits_t *b) { return (b->bit + 7u) / 8u; }

static void sc_put_msb(sc_dcan_bits_t *b, unsigned n, uint32_t chunk) {
  for (unsigned i = n; i-- > 0;) {
    const size_t pos = b->bit++;
    const uint8_t m = (uint8_t)(0x80u >> (pos % 8u));
    if (((chunk >> i) & 1u) != 0u)
      b->buf[pos / 8u] |= m;
    else
      b->buf[pos / 8u] &= (uint8_t)~m;
  }
}

static uint32_t sc_get_msb(sc_dcan_bits_t *b, unsigned n) {
  uint32_t v = 0;
  for (unsigned i = 0; i < n; ++i) {
    const size_t pos = b->bit++;
    v = (v << 1) | ((b->rbuf[pos / 8u] >> (7u - pos % 8u)) & 1u);
  }
  return v;
}

/* A scalar of len bits: its bytes from the least significant, each MSB first; the last, partial
 * byte carries the top len % 8 bits (DroneCAN specification, "Bit and byte ordering"). */
void sc_dcan_put(sc_dcan_bits_t *b, unsigned len, uint64_t v) {
  if (b->failed || b->buf == 0 || len == 0u || len > 64u || b->bit + len > b->cap_bits) {
    b->failed = 1;
    return;
  }
  for (unsigned k = 0; 8u * k < len; ++k) {
    const unsigned n = len - 8u * k < 8u ? len - 8u * k : 8u;
    sc_put_msb(b, n, (uint32_t)((v >> (8u * k)) & ((1u << n) - 1u)));
  }
}

uint64_t sc_dcan_get(sc_dcan_bits_t *b, unsigned len) {
  if (b->failed || len == 0u || len > 64u || b->bit + len > b->cap_bits) {
    b->failed = 1;
    return 0;
  }
  uint64_t v = 0;
  for (unsigned k = 0; 8u * k < len; ++k) {
    const unsigned n = len - 8u * k < 8u ? len - 8u * k : 8u;
    v |= (uint64_t)sc_get_msb(b, n) << (8u * k);
  }
  return v;
}

int64_t sc_dcan_get_signed(sc_dcan_bits_t *b, unsigned len) {
  const uint64_t u = sc_dcan_get(b, len);
  if (len < 64u && (u >> (len - 1u)) != 0u) return (int64_t)(u | ~((1ull << len) - 1u));
  return (int64_t)u;
}

/* ---- floats --------------------------------------------------------------------------------- */

uint32_t sc_dcan_f32_bits(int64_t num, uint32_t den, unsigned frac) {
  if (num == 0 || den == 0u) return 0u;
  const uint32_t sign = num < 0 ? 0x80000000u : 0u;
  const uint64_t a = num < 0 ? (uint64_t)0 - (uint64_t)num : (uint64_t)num;
  uint64_t q = a / den, rem = a % den;
  int k = 0; /* a / den = q * 2^k (+ what rem and sticky hold) */
  int sticky = 0;
  while (q >= (1ull << 26)) {
    sticky |= (int)(q & 1u);
    q >>= 1;
    ++k;
  }
  while (q < (1ull << 25)) {
    rem <<= 1;
    q <<= 1;
    if (rem >= den) {
      rem -= den;
      q |= 1u;
    }
    --k;
  }
  sticky |= rem != 0u;
  uint32_t mant = (uint32_t)(q >> 2);
  if ((q & 2u) != 0u && ((q & 1u) != 0u || sticky || (mant & 1u) != 0u)) ++mant;
  if (mant == (1u << 24)) {
    mant >>= 1;
    ++k;
  }
  const int biased = k + 2 + 23 - (int)frac + 127;
  if (biased >= 255) return sign | 0x7F800000u;
  if (biased <= 0) return sign; /* below the normal range: not reached by this node's values */
  return sign | ((uint32_t)biased << 23) | (mant & 0x7FFFFFu);
}

uint16_t sc_dcan_f16_from_f32(uint32_t f32) {
  const uint32_t sign = f32 & 0x80000000u;
  uint32_t u = f32 ^ sign;
  uint32_t out;
  if (u >= 0x7F800000u) {
    out = u > 0x7F800000u ? 0x7FFFu : 0x7C00u;
  } else {
    u &= ~0xFFFu;
    const uint32_t e = u >> 23;
    if (e > 112u) {
      u -= 112u << 23; /* times 2^-112, exact */
      u += 0x1000u;
    } else {
      /* The product is a binary32 subnormal: round to nearest even on its 2^-149 grid. */
      const uint32_t m = (u & 0x7FFFFFu) | (e != 0u ? 0x800000u : 0u);
      const uint32_t sh = 113u - (e != 0u ? e : 1u);
      uint32_t r = 0;
      if (sh < 26u) {
        r = m >> sh;
        const uint32_t rest = m & ((1u << sh) - 1u), half = 1u << (sh - 1u);
        if (rest > half || (rest == half && (r & 1u) != 0u)) ++r;
      }
      u = r + 0x1001u; /* the Python stack subtracts ~0xFFF as an unbounded integer */
    }
    if (u > (31u << 23)) u = 31u << 23;
    out = (u >> 13) & 0xFFFFu;
  }
  return (uint16_t)(out | (sign >> 16));
}

/* ---- messages ------------------------------------------------------------------------------- */
/* Each message's layout is written once (sc_io_*) and serves both directions: on a writer
 * (b->buf set) every field is put from the struct, which is only read; on a reader every field
 * is got into it. The node encodes what it sends and decodes what it serves; a client (the
 * host's DroneCAN port) does the reverse with the same layouts. */

static int sc_rd(const sc_dcan_bits_t *b) { return b->buf == 0; }

static void sc_io8(sc_dcan_bits_t *b, unsigned len, uint8_t *f) {
  if (sc_rd(b))
    *f = (uint8_t)sc_dcan_get(b, len);
  else
    sc_dcan_put(b, len, *f);
}

static void sc_io16(sc_dcan_bits_t *b, uint16_t *f) {
  if (sc_rd(b))
    *f = (uint16_t)sc_dcan_get(b, 16);
  else
    sc_dcan_put(b, 16, *f);
}

static void sc_io32(sc_dcan_bits_t *b, uint32_t *f) {
  if (sc_rd(b))
    *f = (uint32_t)sc_dcan_get(b, 32);
  else
    sc_dcan_put(b, 32, *f);
}

static void sc_io64(sc_dcan_bits_t *b, unsigned len, uint64_t *f) {
  if (sc_rd(b))
    *f = sc_dcan_get(b, len);
  else
    sc_dcan_put(b, len, *f);
}

static void sc_io_signed(sc_dcan_bits_t *b, unsigned len, int64_t *f) {
  if (sc_rd(b))
    *f = sc_dcan_get_signed(b, len);
  else
    sc_dcan_put(b, len, (uint64_t)*f);
}

static void sc_io_void(sc_dcan_bits_t *b, unsigned len) {
  uint8_t zero = 0;
  sc_io8(b, len, &zero);
}

/* The bytes left for a tail array of bytes (a reader). */
static size_t sc_tail_bytes(const sc_dcan_bits_t *b) {
  return b->bit > b->cap_bits ? 0u : (b->cap_bits - b->bit) / 8u;
}

/* A tail array of bytes (no length on the wire): a reader takes what is left, up to max. */
static void sc_io_tail(sc_dcan_bits_t *b, uint8_t *bytes, uint8_t *n, size_t max) {
  if (sc_rd(b)) {
    const size_t t = sc_tail_bytes(b);
    if (t > max) {
      b->failed = 1;
      return;
    }
    *n = (uint8_t)t;
  }
  for (size_t i = 0; i < *n && i < max; ++i) sc_io8(b, 8, &bytes[i]);
}

static sc_status_t sc_dcan_finish(sc_dcan_bits_t *b, size_t *len) {
  if (b->failed) return SC_ERR_BUF;
  *len = sc_dcan_bits_len(b);
  return SC_OK;
}

static void sc_io_status(sc_dcan_bits_t *b, sc_dcan_node_status_t *m) {
  sc_io32(b, &m->uptime_sec);
  sc_io8(b, 2, &m->health);
  sc_io8(b, 3, &m->mode);
  sc_io8(b, 3, &m->sub_mode);
  sc_io16(b, &m->vendor_status);
}

static void sc_io_node_info(sc_dcan_bits_t *b, sc_dcan_node_info_t *m) {
  sc_io_status(b, &m->status);
  sc_io8(b, 8, &m->sw_major);
  sc_io8(b, 8, &m->sw_minor);
  sc_io8(b, 8, &m->sw_flags);
  sc_io32(b, &m->vcs_commit);
  sc_io64(b, 64, &m->image_crc);
  sc_io8(b, 8, &m->hw_major);
  sc_io8(b, 8, &m->hw_minor);
  for (unsigned i = 0; i < 16u; ++i) sc_io8(b, 8, &m->unique_id[i]);
  uint8_t coa = 0; /* certificate_of_authenticity: none sent; a received one is skipped */
  sc_io8(b, 8, &coa);
  for (unsigned i = 0; i < coa; ++i) sc_io_void(b, 8);
  /* name: a tail array, NUL-terminated in the struct */
  uint8_t n = 0;
  if (!sc_rd(b))
    while (n < SC_DCAN_NAME_MAX && m->name[n] != '\0') ++n;
  sc_io_tail(b, (uint8_t *)m->name, &n, SC_DCAN_NAME_MAX);
  if (sc_rd(b)) m->name[b->failed ? 0u : n] = '\0';
}

/* Value (5 fields, 3-bit tag) or NumericValue (3 fields, 2-bit tag). */
static void sc_io_value(sc_dcan_bits_t *b, sc_dcan_value_t *v, unsigned tag_bits) {
  sc_io8(b, tag_bits, &v->kind);
  if (sc_rd(b)) {
    v->i = 0;
    v->f32 = 0;
    v->str_len = 0;
  }
  switch (v->kind) {
    case SC_DCAN_VAL_EMPTY: break;
    case SC_DCAN_VAL_INT: sc_io_signed(b, 64, &v->i); break;
    case SC_DCAN_VAL_REAL: sc_io32(b, &v->f32); break;
    case SC_DCAN_VAL_BOOL: {
      uint8_t x = (uint8_t)(v->i != 0);
      sc_io8(b, 8, &x);
      if (sc_rd(b)) v->i = x;
      break;
    }
    case SC_DCAN_VAL_STRING:
      sc_io8(b, 8, &v->str_len);
      if (v->str_len > SC_DCAN_PARAM_STR_MAX) {
        b->failed = 1;
        return;
      }
      for (unsigned i = 0; i < v->str_len; ++i) sc_io8(b, 8, &v->str[i]);
      break;
    default: b->failed = 1; /* tags 5..7 do not exist */
  }
  if (tag_bits == 2u && v->kind > SC_DCAN_VAL_REAL) b->failed = 1;
}

static void sc_io_getset_req(sc_dcan_bits_t *b, sc_dcan_getset_req_t *m) {
  uint64_t index = sc_rd(b) ? 0u : m->index; /* uint13 */
  sc_io64(b, 13, &index);
  if (sc_rd(b)) m->index = (uint16_t)index;
  sc_io_value(b, &m->value, 3);
  sc_io_tail(b, m->name, &m->name_len, SC_DCAN_PARAM_NAME_MAX);
}

static void sc_io_getset_resp(sc_dcan_bits_t *b, sc_dcan_getset_resp_t *m) {
  sc_io_void(b, 5);
  sc_io_value(b, &m->value, 3);
  sc_io_void(b, 5);
  sc_io_value(b, &m->def, 3);
  sc_io_void(b, 6);
  sc_io_value(b, &m->max, 2);
  sc_io_void(b, 6);
  sc_io_value(b, &m->min, 2);
  sc_io_tail(b, m->name, &m->name_len, SC_DCAN_PARAM_NAME_MAX);
}

static void sc_io_rawimu(sc_dcan_bits_t *b, sc_dcan_rawimu_t *m) {
  sc_io64(b, 56, &m->timestamp_us);
  sc_io32(b, &m->interval_f32);
  for (unsigned i = 0; i < 3u; ++i) sc_io16(b, &m->rate_latest_f16[i]);
  for (unsigned i = 0; i < 3u; ++i) sc_io32(b, &m->rate_integral_f32[i]);
  for (unsigned i = 0; i < 3u; ++i) sc_io16(b, &m->acc_latest_f16[i]);
  for (unsigned i = 0; i < 3u; ++i) sc_io32(b, &m->acc_integral_f32[i]);
  /* covariance: the tail array, empty ("unknown") when sent; a reader ignores it */
}

/* ExecuteOpcode request {uint8 opcode, int48 argument}; response {int48 argument, bool ok}. */
static void sc_io_opcode_req(sc_dcan_bits_t *b, uint8_t *opcode, int64_t *arg) {
  sc_io8(b, 8, opcode);
  sc_io_signed(b, 48, arg);
}

static void sc_io_opcode_resp(sc_dcan_bits_t *b, int64_t *arg, uint8_t *ok) {
  sc_io_signed(b, 48, arg);
  sc_io8(b, 1, ok);
}

/* Writers: the struct is only read (the casts drop a const the layouts do not need). */
#define SC_DCAN_WRITE(io, m)         \
  do {                               \
    sc_dcan_bits_t b;                \
    sc_dcan_bits_init(&b, out, cap); \
    io(&b, m);                       \
    return sc_dcan_finish(&b, len);  \
  } while (0)
/* Readers: the whole payload, or SC_ERR_LENGTH. */
#define SC_DCAN_READ(io, m)                  \
  do {                                       \
    sc_dcan_bits_t b;                        \
    sc_dcan_bits_init_read(&b, in, len);     \
    io(&b, m);                               \
    return b.failed ? SC_ERR_LENGTH : SC_OK; \
  } while (0)

sc_status_t sc_dcan_enc_node_status(const sc_dcan_node_status_t *m, uint8_t *out, size_t cap,
                                    size_t *len) {
  SC_DCAN_WRITE(sc_io_status, (sc_dcan_node_status_t *)m);
}

sc_status_t sc_dcan_enc_node_info(const sc_dcan_node_info_t *m, uint8_t *out, size_t cap,
                                  size_t *len) {
  SC_DCAN_WRITE(sc_io_node_info, (sc_dcan_node_info_t *)m);
}

sc_status_t sc_dcan_dec_getset_req(const uint8_t *in, size_t len, sc_dcan_getset_req_t *m) {
  SC_DCAN_READ(sc_io_getset_req, m);
}

sc_status_t sc_dcan_enc_getset_resp(const sc_dcan_getset_resp_t *m, uint8_t *out, size_t cap,
                                    size_t *len) {
  SC_DCAN_WRITE(sc_io_getset_resp, (sc_dcan_getset_resp_t *)m);
}

sc_status_t sc_dcan_enc_rawimu(const sc_dcan_rawimu_t *m, uint8_t *out, size_t cap, size_t *len) {
  SC_DCAN_WRITE(sc_io_rawimu, (sc_dcan_rawimu_t *)m);
}

sc_status_t sc_dcan_dec_opcode_req(const uint8_t *in, size_t len, uint8_t *opcode, int64_t *arg) {
  if (len != 7u) return SC_ERR_LENGTH;
  sc_dcan_bits_t b;
  sc_dcan_bits_init_read(&b, in, len);
  sc_io_opcode_req(&b, opcode, arg);
  return b.failed ? SC_ERR_LENGTH : SC_OK;
}

sc_status_t sc_dcan_enc_opcode_resp(int64_t arg, uint8_t ok, uint8_t *out, size_t cap,
                                    size_t *len) {
  uint8_t k = ok != 0u;
  sc_dcan_bits_t b;
  sc_dcan_bits_init(&b, out, cap);
  sc_io_opcode_resp(&b, &arg, &k);
  return sc_dcan_finish(&b, len);
}

/* The client's directions (host): unused by the node, dropped from its image by the linker. */
sc_status_t sc_dcan_dec_node_status(const uint8_t *in, size_t len, sc_dcan_node_status_t *m) {
  if (len != 7u) return SC_ERR_LENGTH;
  SC_DCAN_READ(sc_io_status, m);
}

sc_status_t sc_dcan_dec_node_info(const uint8_t *in, size_t len, sc_dcan_node_info_t *m) {
  SC_DCAN_READ(sc_io_node_info, m);
}

sc_status_t sc_dcan_enc_getset_req(const sc_dcan_getset_req_t *m, uint8_t *out, size_t cap,
                                   size_t *len) {
  SC_DCAN_WRITE(sc_io_getset_req, (sc_dcan_getset_req_t *)m);
}

sc_status_t sc_dcan_dec_getset_resp(const uint8_t *in, size_t len, sc_dcan_getset_resp_t *m) {
  SC_DCAN_READ(sc_io_getset_resp, m);
}

sc_status_t sc_dcan_dec_rawimu(const uint8_t *in, size_t len, sc_dcan_rawimu_t *m) {
  if (len < 47u) return SC_ERR_LENGTH; /* the fixed part: 7 + 4 + 6 + 12 + 6 + 12 bytes */
  SC_DCAN_READ(sc_io_rawimu, m);
}

sc_status_t sc_dcan_enc_opcode_req(uint8_t opcode, int64_t arg, uint8_t *out, size_t cap,
                                   size_t *len) {
  sc_dcan_bits_t b;
  sc_dcan_bits_init(&b, out, cap);
  sc_io_opcode_req(&b, &opcode, &arg);
  return sc_dcan_finish(&b, len);
}

sc_status_t sc_dcan_dec_opcode_resp(const uint8_t *in, size_t len, int64_t *arg, uint8_t *ok) {
  if (len != 7u) return SC_ERR_LENGTH;
  sc_dcan_bits_t b;
  sc_dcan_bits_init_read(&b, in, len);
  sc_io_opcode_resp(&b, arg, ok);
  return b.failed ? SC_ERR_LENGTH : SC_OK;
}

sc_status_t sc_dcan_enc_alloc(uint8_t node_id, uint8_t first, const uint8_t *uid, size_t uid_len,
                              uint8_t *out, size_t cap, size_t *len) {
  if (uid_len > 16u) return SC_ERR_ARG;
  sc_dcan_bits_t b;
  sc_dcan_bits_init(&b, out, cap);
  sc_dcan_put(&b, 7, node_id);
  sc_dcan_put(&b, 1, first != 0u);
  for (size_t i = 0; i < uid_len; ++i) sc_dcan_put(&b, 8, uid[i]);
  return sc_dcan_finish(&b, len);
}

sc_status_t sc_dcan_dec_alloc(const uint8_t *in, size_t len, uint8_t *node_id, uint8_t *first,
                              uint8_t uid[16], size_t *uid_len) {
  if (len < 1u || len > 17u) return SC_ERR_LENGTH;
  sc_dcan_bits_t b;
  sc_dcan_bits_init_read(&b, in, len);
  *node_id = (uint8_t)sc_dcan_get(&b, 7);
  *first = (uint8_t)sc_dcan_get(&b, 1);
  *uid_len = len - 1u;
  for (size_t i = 0; i < *uid_len; ++i) uid[i] = (uint8_t)sc_dcan_get(&b, 8);
  return SC_OK;
}
