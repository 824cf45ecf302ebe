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

static sc_status_t sc_dcan_finish(sc_dcan_bits_t *b, size_t *len) {
  if (b->failed) return SC_ERR_BUF;
  *len = sc_dcan_bits_len(b);
  return SC_OK;
}

static void sc_enc_status(sc_dcan_bits_t *b, const sc_dcan_node_status_t *m) {
  sc_dcan_put(b, 32, m->uptime_sec);
  sc_dcan_put(b, 2, m->health);
  sc_dcan_put(b, 3, m->mode);
  sc_dcan_put(b, 3, m->sub_mode);
  sc_dcan_put(b, 16, m->vendor_status);
}

sc_status_t sc_dcan_enc_node_status(const sc_dcan_node_status_t *m, uint8_t *out, size_t cap,
                                    size_t *len) {
  sc_dcan_bits_t b;
  sc_dcan_bits_init(&b, out, cap);
  sc_enc_status(&b, m);
  return sc_dcan_finish(&b, len);
}

sc_status_t sc_dcan_enc_node_info(const sc_dcan_node_info_t *m, uint8_t *out, size_t cap,
                                  size_t *len) {
  sc_dcan_bits_t b;
  sc_dcan_bits_init(&b, out, cap);
  sc_enc_status(&b, &m->status);
  sc_dcan_put(&b, 8, m->sw_major);
  sc_dcan_put(&b, 8, m->sw_minor);
  sc_dcan_put(&b, 8, m->sw_flags);
  sc_dcan_put(&b, 32, m->vcs_commit);
  sc_dcan_put(&b, 64, m->image_crc);
  sc_dcan_put(&b, 8, m->hw_major);
  sc_dcan_put(&b, 8, m->hw_minor);
  for (unsigned i = 0; i < 16u; ++i) sc_dcan_put(&b, 8, m->unique_id[i]);
  sc_dcan_put(&b, 8, 0u); /* certificate_of_authenticity: empty */
  for (unsigned i = 0; i < SC_DCAN_NAME_MAX && m->name[i] != '\0'; ++i)
    sc_dcan_put(&b, 8, (uint8_t)m->name[i]); /* tail array: no length */
  return sc_dcan_finish(&b, len);
}

/* Value (5 fields, 3-bit tag) or NumericValue (3 fields, 2-bit tag). */
static void sc_dec_value(sc_dcan_bits_t *b, sc_dcan_value_t *v) {
  v->kind = (uint8_t)sc_dcan_get(b, 3);
  v->i = 0;
  v->f32 = 0;
  v->str_len = 0;
  switch (v->kind) {
    case SC_DCAN_VAL_EMPTY: break;
    case SC_DCAN_VAL_INT: v->i = sc_dcan_get_signed(b, 64); break;
    case SC_DCAN_VAL_REAL: v->f32 = (uint32_t)sc_dcan_get(b, 32); break;
    case SC_DCAN_VAL_BOOL: v->i = (int64_t)sc_dcan_get(b, 8); break;
    case SC_DCAN_VAL_STRING: {
      const unsigned n = (unsigned)sc_dcan_get(b, 8);
      if (n > SC_DCAN_PARAM_STR_MAX) {
        b->failed = 1;
        return;
      }
      v->str_len = (uint8_t)n;
      for (unsigned i = 0; i < n; ++i) v->str[i] = (uint8_t)sc_dcan_get(b, 8);
      break;
    }
    default: b->failed = 1; /* tags 5..7 do not exist */
  }
}

static void sc_enc_value(sc_dcan_bits_t *b, const sc_dcan_value_t *v, unsigned tag_bits) {
  sc_dcan_put(b, tag_bits, v->kind);
  switch (v->kind) {
    case SC_DCAN_VAL_INT: sc_dcan_put(b, 64, (uint64_t)v->i); break;
    case SC_DCAN_VAL_REAL: sc_dcan_put(b, 32, v->f32); break;
    case SC_DCAN_VAL_BOOL: sc_dcan_put(b, 8, (uint64_t)(v->i != 0)); break;
    case SC_DCAN_VAL_STRING:
      sc_dcan_put(b, 8, v->str_len);
      for (unsigned i = 0; i < v->str_len; ++i) sc_dcan_put(b, 8, v->str[i]);
      break;
    default: break;
  }
}

/* The bytes left for a tail array of bytes; fails on a partial byte. */
static size_t sc_tail_bytes(const sc_dcan_bits_t *b) {
  return b->bit > b->cap_bits ? 0u : (b->cap_bits - b->bit) / 8u;
}

sc_status_t sc_dcan_dec_getset_req(const uint8_t *in, size_t len, sc_dcan_getset_req_t *m) {
  sc_dcan_bits_t b;
  sc_dcan_bits_init_read(&b, in, len);
  m->index = (uint16_t)sc_dcan_get(&b, 13);
  sc_dec_value(&b, &m->value);
  if (b.failed) return SC_ERR_LENGTH;
  const size_t n = sc_tail_bytes(&b);
  if (n > SC_DCAN_PARAM_NAME_MAX) return SC_ERR_LENGTH;
  m->name_len = (uint8_t)n;
  for (size_t i = 0; i < n; ++i) m->name[i] = (uint8_t)sc_dcan_get(&b, 8);
  return b.failed ? SC_ERR_LENGTH : SC_OK;
}

sc_status_t sc_dcan_enc_getset_resp(const sc_dcan_getset_resp_t *m, uint8_t *out, size_t cap,
                                    size_t *len) {
  sc_dcan_bits_t b;
  sc_dcan_bits_init(&b, out, cap);
  sc_dcan_put(&b, 5, 0u);
  sc_enc_value(&b, &m->value, 3);
  sc_dcan_put(&b, 5, 0u);
  sc_enc_value(&b, &m->def, 3);
  sc_dcan_put(&b, 6, 0u);
  sc_enc_value(&b, &m->max, 2);
  sc_dcan_put(&b, 6, 0u);
  sc_enc_value(&b, &m->min, 2);
  for (unsigned i = 0; i < m->name_len && i < SC_DCAN_PARAM_NAME_MAX; ++i)
    sc_dcan_put(&b, 8, m->name[i]);
  return sc_dcan_finish(&b, len);
}

sc_status_t sc_dcan_enc_rawimu(const sc_dcan_rawimu_t *m, uint8_t *out, size_t cap, size_t *len) {
  sc_dcan_bits_t b;
  sc_dcan_bits_init(&b, out, cap);
  sc_dcan_put(&b, 56, m->timestamp_us & ((1ull << 56) - 1u));
  sc_dcan_put(&b, 32, m->interval_f32);
  for (unsigned i = 0; i < 3u; ++i) sc_dcan_put(&b, 16, m->rate_latest_f16[i]);
  for (unsigned i = 0; i < 3u; ++i) sc_dcan_put(&b, 32, m->rate_integral_f32[i]);
  for (unsigned i = 0; i < 3u; ++i) sc_dcan_put(&b, 16, m->acc_latest_f16[i]);
  for (unsigned i = 0; i < 3u; ++i) sc_dcan_put(&b, 32, m->acc_integral_f32[i]);
  /* covariance: the tail array, empty ("unknown") */
  return sc_dcan_finish(&b, len);
}

sc_status_t sc_dcan_dec_opcode_req(const uint8_t *in, size_t len, uint8_t *opcode, int64_t *arg) {
  if (len != 7u) return SC_ERR_LENGTH;
  sc_dcan_bits_t b;
  sc_dcan_bits_init_read(&b, in, len);
  *opcode = (uint8_t)sc_dcan_get(&b, 8);
  *arg = sc_dcan_get_signed(&b, 48);
  return SC_OK;
}

sc_status_t sc_dcan_enc_opcode_resp(int64_t arg, uint8_t ok, uint8_t *out, size_t cap,
                                    size_t *len) {
  sc_dcan_bits_t b;
  sc_dcan_bits_init(&b, out, cap);
  sc_dcan_put(&b, 48, (uint64_t)arg & ((1ull << 48) - 1u));
  sc_dcan_put(&b, 1, ok != 0u);
  return sc_dcan_finish(&b, len);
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
