// The wire records of sc/wire.h (one definition of every wire record): every
// record by a round trip and against a golden byte string written out by hand from the layout
// in docs/protocol.md (not produced by the encoder under test), plus the decoders' refusals
// and the NRC names of ISO 14229-1 annex A.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "sc/wire.h"

namespace {

using Bytes = std::vector<std::uint8_t>;

TEST(Wire, StatusRecordGoldenAndRoundTrip) {
  sc_status_record_t r{};
  r.version = SC_DEVICE_STATUS_VERSION;
  r.flags = SC_DEVICE_ST_IMAGE_VALID | SC_DEVICE_ST_LOCKOUT;
  r.active_slot = 1;
  r.session = SC_UDS_SESSION_PROGRAMMING;
  r.image_seq = 0x01020304;
  r.cal_id = 0xA1B2C3D4;
  r.field_seq = 5;
  r.samples = 6;
  r.saturations = 7;
  r.temp_clamps = 8;
  r.corrupt_slots = 9;
  r.corrupt_field = 10;
  r.flash_errors = 11;
  r.image_writes = 12;
  r.resets = 13;
  r.max_erase = 0xFFFFFFFF;
  r.field_source = 3;
  r.routine_state = 4;
  r.routine_reason = 5;
  r.stream_mode = SC_STREAM_BOTH;
  r.flags2 = SC_DEVICE_ST2_STORED_IN_USE | SC_DEVICE_ST2_SA_DELAY;
  r.sa_failed = 2;
  r.stream_epoch = 0x1234;
  r.install_refused = 0x00000101;
  r.input_saturations = 0x0A0B0C0D;
  r.overloads = 0x00000102;
  const Bytes golden = {
      0x03, 0x81, 0x01, 0x02,                          // version 3, flags, slot, session
      0x04, 0x03, 0x02, 0x01, 0xD4, 0xC3, 0xB2, 0xA1,  // image_seq, cal_id
      0x05, 0,    0,    0,    0x06, 0,    0,    0,
      0x07, 0,    0,    0,  // field_seq, samples, saturations
      0x08, 0,    0,    0,    0x09, 0,    0,    0,
      0x0A, 0,    0,    0,  // clamps, corrupt slots, corrupt field
      0x0B, 0,    0,    0,    0x0C, 0,    0,    0,
      0x0D, 0,    0,    0,                           // flash errors, image writes, resets
      0xFF, 0xFF, 0xFF, 0xFF,                        // max erase
      0x03, 0x04, 0x05, 0x03,                        // source, routine state/reason, mode
      0x03, 0x02, 0x34, 0x12, 0x01, 0x01, 0,    0,   // flags2, sa_failed, epoch, refused
      0x0D, 0x0C, 0x0B, 0x0A, 0x02, 0x01, 0,    0};  // input saturations, overloads (v3)
  ASSERT_EQ(golden.size(), SC_DEVICE_STATUS_LEN);
  Bytes b(SC_DEVICE_STATUS_LEN + 4, 0xEE);
  std::size_t len = 0;
  ASSERT_EQ(sc_status_record_encode(&r, b.data(), b.size(), &len), SC_OK);
  ASSERT_EQ(len, SC_DEVICE_STATUS_LEN);
  b.resize(len);
  EXPECT_EQ(b, golden);
  sc_status_record_t d{};
  ASSERT_EQ(sc_status_record_decode(golden.data(), golden.size(), &d), SC_OK);
  EXPECT_EQ(d.cal_id, r.cal_id);
  EXPECT_EQ(d.max_erase, r.max_erase);
  EXPECT_EQ(d.stream_epoch, r.stream_epoch);
  EXPECT_EQ(d.install_refused, r.install_refused);
  EXPECT_EQ(d.input_saturations, r.input_saturations);
  EXPECT_EQ(d.overloads, r.overloads);
  // Older firmware's records still decode: version 2 (64 bytes) without the v3 counters.
  Bytes v2(golden.begin(), golden.begin() + SC_DEVICE_STATUS_V2_LEN);
  v2[0] = 2;
  sc_status_record_t d2{};
  ASSERT_EQ(sc_status_record_decode(v2.data(), v2.size(), &d2), SC_OK);
  EXPECT_EQ(d2.version, 2u);
  EXPECT_EQ(d2.install_refused, r.install_refused);
  EXPECT_EQ(d2.input_saturations, 0u);
  EXPECT_EQ(d2.overloads, 0u);
  sc_status_record_t k3{};  // a version 3 header over 64 bytes is the wrong length
  EXPECT_EQ(sc_status_record_decode(golden.data(), SC_DEVICE_STATUS_V2_LEN, &k3), SC_ERR_LENGTH);
  EXPECT_EQ(d.flags2, r.flags2);
  EXPECT_EQ(d.sa_failed, r.sa_failed);
  EXPECT_EQ(d.stream_mode, r.stream_mode);
  EXPECT_EQ(std::memcmp(&d.image_seq, &r.image_seq, 12 * sizeof(std::uint32_t)), 0);
  // Too small a buffer, a wrong length, an unknown version: refused, *out untouched.
  EXPECT_EQ(sc_status_record_encode(&r, b.data(), SC_DEVICE_STATUS_LEN - 1, &len), SC_ERR_BUF);
  sc_status_record_t keep{};
  keep.cal_id = 77;
  EXPECT_EQ(sc_status_record_decode(golden.data(), golden.size() - 1, &keep), SC_ERR_LENGTH);
  Bytes v4 = golden;
  v4[0] = 4;
  EXPECT_EQ(sc_status_record_decode(v4.data(), v4.size(), &keep), SC_ERR_VERSION);
  v4[0] = 0;
  EXPECT_EQ(sc_status_record_decode(v4.data(), v4.size(), &keep), SC_ERR_VERSION);
  EXPECT_EQ(sc_status_record_decode(golden.data(), 0, &keep), SC_ERR_LENGTH);
  EXPECT_EQ(keep.cal_id, 77u);
  // Version 1 (56 bytes, older firmware) still decodes; the version-2 fields read as zero.
  Bytes v1(golden.begin(), golden.begin() + SC_DEVICE_STATUS_V1_LEN);
  v1[0] = 1;
  ASSERT_EQ(sc_status_record_decode(v1.data(), v1.size(), &d), SC_OK);
  EXPECT_EQ(d.version, 1u);
  EXPECT_EQ(d.cal_id, r.cal_id);
  EXPECT_EQ(d.install_refused, 0u);
  EXPECT_EQ(d.flags2, 0u);
}

TEST(Wire, RoutineRecordGoldenAndRoundTrip) {
  sc_routine_record_t r{};
  r.state = 3;
  r.reason = 1;
  r.pose = 2;
  r.progress_pct = 100;
  r.committed = 1;
  r.positions = 4;
  r.bias_rad_s[0] = -1;
  r.bias_rad_s[1] = 0x00400000;  // 1 rad/s in Q10.22
  r.bias_rad_s[2] = INT32_MIN;
  r.sigma_rad_s[0] = 1;
  r.sigma_rad_s[1] = 2;
  r.sigma_rad_s[2] = INT32_MAX;
  const Bytes golden = {3, 1, 2,    100, 1, 4, 0xFF, 0xFF, 0xFF, 0xFF, 0, 0,    0x40, 0,    0,
                        0, 0, 0x80, 1,   0, 0, 0,    2,    0,    0,    0, 0xFF, 0xFF, 0xFF, 0x7F};
  ASSERT_EQ(golden.size(), SC_ROUTINE_RECORD_LEN);
  Bytes b(SC_ROUTINE_RECORD_LEN);
  std::size_t len = 0;
  ASSERT_EQ(sc_routine_record_encode(&r, b.data(), b.size(), &len), SC_OK);
  EXPECT_EQ(len, SC_ROUTINE_RECORD_LEN);
  EXPECT_EQ(b, golden);
  sc_routine_record_t d{};
  ASSERT_EQ(sc_routine_record_decode(golden.data(), golden.size(), &d), SC_OK);
  EXPECT_EQ(std::memcmp(&d, &r, sizeof d), 0);
  EXPECT_EQ(sc_routine_record_decode(golden.data(), 29, &d), SC_ERR_LENGTH);
  EXPECT_EQ(sc_routine_record_encode(&r, b.data(), 29, &len), SC_ERR_BUF);
}

TEST(Wire, RoutineOptionsGoldenAndRoundTrip) {
  sc_routine_opt_t o{};
  o.lat_udeg = -45500000;  // -45.5 deg: 0xFD49B9A0
  o.duration_s = 300;
  o.positions = 4;
  std::uint8_t b[8];
  std::size_t len = 0;
  ASSERT_EQ(sc_routine_opt_encode(&o, 0, b, sizeof b, &len), SC_OK);
  EXPECT_EQ(Bytes(b, b + len), (Bytes{0xA0, 0xB9, 0x49, 0xFD, 0x2C, 0x01}));
  ASSERT_EQ(sc_routine_opt_encode(&o, 1, b, sizeof b, &len), SC_OK);
  EXPECT_EQ(Bytes(b, b + len), (Bytes{0xA0, 0xB9, 0x49, 0xFD, 0x2C, 0x01, 0x04}));
  sc_routine_opt_t d{};
  ASSERT_EQ(sc_routine_opt_decode(b, 7, 1, &d), SC_OK);
  EXPECT_EQ(d.lat_udeg, o.lat_udeg);
  EXPECT_EQ(d.duration_s, 300);
  EXPECT_EQ(d.positions, 4);
  ASSERT_EQ(sc_routine_opt_decode(b, 6, 0, &d), SC_OK);
  EXPECT_EQ(d.positions, 1);
  EXPECT_EQ(sc_routine_opt_decode(b, 7, 0, &d), SC_ERR_LENGTH);
  EXPECT_EQ(sc_routine_opt_decode(b, 6, 1, &d), SC_ERR_LENGTH);
  EXPECT_EQ(sc_routine_opt_encode(&o, 1, b, 6, &len), SC_ERR_BUF);
}

TEST(Wire, FieldBiasAndStreamConfigGoldenAndRoundTrip) {
  const sc_q10_22_t fb[3] = {1, -2, 0x12345678};
  std::uint8_t b[16];
  std::size_t len = 0;
  ASSERT_EQ(sc_field_bias_record_encode(fb, b, sizeof b, &len), SC_OK);
  EXPECT_EQ(Bytes(b, b + len), (Bytes{1, 0, 0, 0, 0xFE, 0xFF, 0xFF, 0xFF, 0x78, 0x56, 0x34, 0x12}));
  sc_q10_22_t d[3] = {0, 0, 0};
  ASSERT_EQ(sc_field_bias_record_decode(b, len, d), SC_OK);
  EXPECT_EQ(d[1], -2);
  EXPECT_EQ(d[2], 0x12345678);
  EXPECT_EQ(sc_field_bias_record_decode(b, 11, d), SC_ERR_LENGTH);
  EXPECT_EQ(sc_field_bias_record_decode(b, 13, d), SC_ERR_LENGTH);

  sc_stream_config_t c{SC_STREAM_COMP, 200, 0x180};
  ASSERT_EQ(sc_stream_config_encode(&c, b, sizeof b, &len), SC_OK);
  EXPECT_EQ(Bytes(b, b + len), (Bytes{0x02, 0xC8, 0x00, 0x80, 0x01}));
  sc_stream_config_t cd{};
  ASSERT_EQ(sc_stream_config_decode(b, len, &cd), SC_OK);
  EXPECT_EQ(cd.mode, SC_STREAM_COMP);
  EXPECT_EQ(cd.rate_hz, 200);
  EXPECT_EQ(cd.base_id, 0x180);
  b[0] = 4;  // no such mode
  EXPECT_EQ(sc_stream_config_decode(b, len, &cd), SC_ERR_FIELD);
  EXPECT_EQ(sc_stream_config_decode(b, 4, &cd), SC_ERR_LENGTH);
}

TEST(Wire, StreamSetGoldenAndRoundTrip) {
  sc_stream_set_t s{};
  const std::int32_t v[6] = {1, -1, 0x01020304, INT32_MIN, INT32_MAX, 0};
  for (int i = 0; i < 6; ++i) s.v[i] = v[i];
  s.temp_degc = 25 * 65536;  // 0x00190000
  s.seq = 0xBEEF;
  s.flags = SC_STREAM_FLAG_RESTART | (2u << SC_STREAM_EPOCH_SHIFT) | SC_FLAG_SATURATED;
  s.kind = SC_STREAM_KIND_RAW;
  std::uint8_t fr[SC_STREAM_FRAMES][8];
  sc_stream_set_encode(&s, fr);
  const std::uint8_t golden[SC_STREAM_FRAMES][8] = {{1, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF},
                                                    {0x04, 0x03, 0x02, 0x01, 0, 0, 0, 0x80},
                                                    {0xFF, 0xFF, 0xFF, 0x7F, 0, 0, 0, 0},
                                                    {0, 0, 0x19, 0, 0xEF, 0xBE, 0x2A, 0x01}};
  EXPECT_EQ(std::memcmp(fr, golden, sizeof fr), 0);
  sc_stream_set_t d{};
  ASSERT_EQ(sc_stream_set_decode(golden, &d), SC_OK);
  EXPECT_EQ(std::memcmp(&d, &s, sizeof d), 0);
  std::uint8_t bad[SC_STREAM_FRAMES][8];
  std::memcpy(bad, golden, sizeof bad);
  bad[3][7] = 0x03;  // unknown kind
  EXPECT_EQ(sc_stream_set_decode(bad, &d), SC_ERR_FIELD);
}

// The NRC names of ISO 14229-1 annex A; 0x36 was "exceedNumberOfAttempts" in the host's old
// copy and "exceededNumberOfAttempts" in the device's: one table now, the standard's spelling.
TEST(Wire, NrcNamesAreTheStandards) {
  EXPECT_STREQ(sc_nrc_name(0x36), "exceededNumberOfAttempts");
  EXPECT_STREQ(sc_nrc_name(0x35), "invalidKey");
  EXPECT_STREQ(sc_nrc_name(0x37), "requiredTimeDelayNotExpired");
  EXPECT_STREQ(sc_nrc_name(0x13), "incorrectMessageLengthOrInvalidFormat");
  EXPECT_STREQ(sc_nrc_name(0x78), "requestCorrectlyReceived-ResponsePending");
  EXPECT_STREQ(sc_nrc_name(0x7F), "serviceNotSupportedInActiveSession");
  EXPECT_STREQ(sc_nrc_name(0x00), "positiveResponse");
  EXPECT_STREQ(sc_nrc_name(0x99), "unknownNRC");
}

}  // namespace
