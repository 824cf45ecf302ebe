// Shared by test_uds.cpp and test_i2c_target.cpp: a fake device behind the UDS handler table
// (sc_uds_ops_t), hex helpers, and the SecurityAccess key computed with OpenSSL (an
// implementation independent of the firmware's HMAC).
#pragma once

#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <array>
#include <cctype>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
#include "sc/protocol.h"
#include "sc/uds.h"
}

namespace sc_test {

using Bytes = std::vector<uint8_t>;

inline Bytes hex(const std::string &s) {
  Bytes v;
  std::string digits;
  for (char c : s)
    if (std::isxdigit(static_cast<unsigned char>(c))) digits += c;
  if (digits.size() % 2) throw std::runtime_error("odd hex: " + s);
  for (size_t i = 0; i < digits.size(); i += 2)
    v.push_back(static_cast<uint8_t>(std::stoi(digits.substr(i, 2), nullptr, 16)));
  return v;
}

inline std::string to_hex(const Bytes &v) {
  static const char *d = "0123456789ABCDEF";
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) s += ' ';
    s += d[v[i] >> 4];
    s += d[v[i] & 15];
  }
  return s;
}

inline Bytes openssl_key(const uint8_t *secret, const uint8_t *seed) {
  uint8_t mac[32];
  unsigned len = 0;
  HMAC(EVP_sha256(), secret, SC_UDS_SECRET_LEN, seed, SC_UDS_SEED_LEN, mac, &len);
  return Bytes(mac, mac + SC_UDS_KEY_LEN);
}

constexpr uint16_t kDidSecure = 0xFD03;  // readable only when unlocked
constexpr uint16_t kDidRefuse = 0xFD04;  // the read handler answers 0x22
constexpr uint16_t kDidLarge = 0xFD10;   // 3000 bytes: two of them do not fit one response

// A device with the DIDs and routines of docs/protocol.md, in memory. The image "decodes" when
// it starts with 'S' (the real glue decodes it with sc_image_decode).
struct FakeDevice {
  sc_uds_ops_t ops{};
  sc_sa_t sa{};
  std::array<uint8_t, SC_UDS_SECRET_LEN> secret{};
  const uint32_t *now = nullptr;

  std::map<uint16_t, Bytes> value;
  bool entropy_fail = false;
  bool entropy_constant = false;
  uint32_t entropy_calls = 0;
  sc_nrc_t store_rc = SC_NRC_POSITIVE_RESPONSE;  // final answer of a write
  sc_nrc_t reset_rc = SC_NRC_POSITIVE_RESPONSE;
  uint32_t busy_ms = 0;  // >0: writes / routine starts answer 0x78 and finish after this long
  uint32_t busy_until = 0;
  bool moving = false;
  bool running = false;
  int pending_kind = 0;  // 1 write, 2 routine
  uint16_t pending_did = 0;
  Bytes pending_data;
  std::vector<uint8_t> resets;
  std::vector<uint8_t> sessions;

  static constexpr sc_uds_did_desc_t kDids[] = {
      {SC_DID_SERIAL_NUMBER, SC_UDS_DID_READ, 0},
      {SC_DID_FW_VERSION, SC_UDS_DID_READ, 0},
      {SC_DID_PARAM_IMAGE, SC_UDS_DID_READ | SC_UDS_DID_WRITE, 0},
      {SC_DID_STATUS, SC_UDS_DID_READ, 0},
      {SC_DID_FIELD_BIAS, SC_UDS_DID_READ | SC_UDS_DID_WRITE, 12},
      {kDidSecure, SC_UDS_DID_READ | SC_UDS_DID_READ_SECURE, 0},
      {kDidRefuse, SC_UDS_DID_READ, 0},
      {kDidLarge, SC_UDS_DID_READ, 0},
  };
  static constexpr uint16_t kRids[] = {SC_RID_ZERO_RATE, SC_RID_REVERSAL};

  explicit FakeDevice(const uint32_t *clock) : now(clock) {
    for (size_t i = 0; i < secret.size(); ++i) secret[i] = static_cast<uint8_t>(0xA0 + i);
    value[SC_DID_SERIAL_NUMBER] = hex("53 43 2D 54 45 53 54 2D 30 30 30 30 30 30 30 31");
    value[SC_DID_FW_VERSION] = hex("31 2E 32 2E 33");
    value[SC_DID_PARAM_IMAGE] = hex("53 01 02 03");
    value[SC_DID_STATUS] = hex("01 00 00 00");
    value[SC_DID_FIELD_BIAS] = Bytes(12, 0);
    value[kDidSecure] = hex("5E C2");
    value[kDidLarge] = Bytes(3000, 0x4C);
    ops.ctx = this;
    ops.dids = kDids;
    ops.did_count = sizeof kDids / sizeof kDids[0];
    ops.rids = kRids;
    ops.rid_count = 2;
    ops.read_did = &read_did;
    ops.write_did = &write_did;
    ops.routine = &routine;
    ops.poll_pending = &poll_pending;
    ops.ecu_reset = &ecu_reset;
    ops.session_changed = &session_changed;
    if (sc_sa_init(&sa, secret.data(), &entropy, this, 0) != SC_OK)
      throw std::runtime_error("sa init");
  }

  static FakeDevice *self(void *ctx) { return static_cast<FakeDevice *>(ctx); }

  static sc_status_t entropy(void *ctx, uint8_t *buf, uint32_t len) {
    FakeDevice *d = self(ctx);
    if (d->entropy_fail) return SC_ERR_STATE;
    d->entropy_calls++;
    for (uint32_t i = 0; i < len; ++i)
      buf[i] = d->entropy_constant ? 0x42 : static_cast<uint8_t>(d->entropy_calls * 31 + i * 7);
    return SC_OK;
  }
  static sc_nrc_t read_did(void *ctx, uint16_t did, uint8_t *buf, size_t cap, size_t *len) {
    FakeDevice *d = self(ctx);
    if (did == kDidRefuse) return SC_NRC_CONDITIONS_NOT_CORRECT;
    auto it = d->value.find(did);
    if (it == d->value.end()) return SC_NRC_REQUEST_OUT_OF_RANGE;
    if (it->second.size() > cap) return SC_NRC_RESPONSE_TOO_LONG;
    std::copy(it->second.begin(), it->second.end(), buf);
    *len = it->second.size();
    return SC_NRC_POSITIVE_RESPONSE;
  }
  static sc_nrc_t write_did(void *ctx, uint16_t did, const uint8_t *data, size_t len) {
    FakeDevice *d = self(ctx);
    if (did == SC_DID_PARAM_IMAGE && data[0] != 'S') return SC_NRC_REQUEST_OUT_OF_RANGE;
    if (d->busy_ms) {
      d->pending_kind = 1;
      d->pending_did = did;
      d->pending_data.assign(data, data + len);  // the glue copies: the buffer is not kept
      d->busy_until = *d->now + d->busy_ms;
      return SC_NRC_RESPONSE_PENDING;
    }
    if (d->store_rc != SC_NRC_POSITIVE_RESPONSE) return d->store_rc;
    d->value[did].assign(data, data + len);
    return SC_NRC_POSITIVE_RESPONSE;
  }
  // Start takes a 2-byte option (duration in s, 1..60); status record 1 byte (0 = running);
  // results: 13 bytes (status + 3 x int32 bias).
  static sc_nrc_t routine(void *ctx, uint8_t sub, uint16_t rid, const uint8_t *opt, size_t opt_len,
                          uint8_t *out, size_t cap, size_t *out_len) {
    FakeDevice *d = self(ctx);
    (void)rid;
    (void)cap;
    *out_len = 0;
    switch (sub) {
      case SC_UDS_ROUTINE_START:
        if (opt_len != 2) return SC_NRC_INCORRECT_LENGTH;
        if (opt[0] != 0 || opt[1] == 0 || opt[1] > 60) return SC_NRC_REQUEST_OUT_OF_RANGE;
        if (d->running) return SC_NRC_REQUEST_SEQUENCE_ERROR;
        if (d->moving) return SC_NRC_CONDITIONS_NOT_CORRECT;
        if (d->busy_ms) {
          d->pending_kind = 2;
          d->busy_until = *d->now + d->busy_ms;
          return SC_NRC_RESPONSE_PENDING;
        }
        d->running = true;
        out[0] = 0x00;
        *out_len = 1;
        return SC_NRC_POSITIVE_RESPONSE;
      case SC_UDS_ROUTINE_STOP:
        if (!d->running) return SC_NRC_REQUEST_SEQUENCE_ERROR;
        d->running = false;
        return SC_NRC_POSITIVE_RESPONSE;
      default:
        if (!d->running) return SC_NRC_REQUEST_SEQUENCE_ERROR;
        for (size_t i = 0; i < 13; ++i) out[i] = static_cast<uint8_t>(i == 0 ? 0x01 : i);
        *out_len = 13;
        return SC_NRC_POSITIVE_RESPONSE;
    }
  }
  static sc_nrc_t poll_pending(void *ctx, uint8_t *out, size_t cap, size_t *out_len) {
    FakeDevice *d = self(ctx);
    (void)cap;
    *out_len = 0;
    if (d->pending_kind == 0) return SC_NRC_GENERAL_REJECT;
    if (static_cast<int32_t>(*d->now - d->busy_until) < 0) return SC_NRC_RESPONSE_PENDING;
    const int kind = d->pending_kind;
    d->pending_kind = 0;
    if (kind == 1) {
      if (d->store_rc != SC_NRC_POSITIVE_RESPONSE) return d->store_rc;
      d->value[d->pending_did] = d->pending_data;
      return SC_NRC_POSITIVE_RESPONSE;
    }
    d->running = true;
    out[0] = 0x00;
    *out_len = 1;
    return SC_NRC_POSITIVE_RESPONSE;
  }
  static sc_nrc_t ecu_reset(void *ctx, uint8_t type) {
    FakeDevice *d = self(ctx);
    if (d->reset_rc != SC_NRC_POSITIVE_RESPONSE) return d->reset_rc;
    d->resets.push_back(type);
    return SC_NRC_POSITIVE_RESPONSE;
  }
  static void session_changed(void *ctx, uint8_t session) {
    self(ctx)->sessions.push_back(session);
  }
};

}  // namespace sc_test
