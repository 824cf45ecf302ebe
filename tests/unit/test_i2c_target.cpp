// I2C target register machine of firmware/core: register sequences as an SMBus host would run
// them (I2C-block transfers of at most 32 data bytes), against the fake device of
// test_uds_fake.hpp. Map: sc/protocol.h and docs/protocol.md.
#include <gtest/gtest.h>

#include "test_uds_fake.hpp"

extern "C" {
#include "sc/i2c_target.h"
#include "sc/image.h"
#include "sc/uds.h"
}

namespace {

using sc_test::Bytes;
using sc_test::FakeDevice;
using sc_test::hex;

struct I2c {
  uint32_t now = 0;
  FakeDevice dev{&now};
  std::unique_ptr<sc_i2c_target_t> t{new sc_i2c_target_t};

  I2c() {
    sc_i2c_config_t c{&dev.ops, &dev.sa};
    if (sc_i2c_init(t.get(), &c, 0) != SC_OK) throw std::runtime_error("init");
  }
  sc_status_t w(uint8_t reg, const Bytes &data) {
    Bytes b{reg};
    b.insert(b.end(), data.begin(), data.end());
    return sc_i2c_write(t.get(), b.data(), b.size(), now);
  }
  Bytes r(uint8_t reg, size_t n) {
    EXPECT_EQ(sc_i2c_write(t.get(), &reg, 1, now), SC_OK);
    Bytes out(n);
    EXPECT_EQ(sc_i2c_read(t.get(), out.data(), n, now), n);
    return out;
  }
  Bytes status() { return r(SC_I2C_REG_STATUS, SC_I2C_STATUS_LEN); }
  uint8_t result() { return status()[1]; }
  uint8_t flags() { return status()[0]; }
  void cmd(const Bytes &c) { ASSERT_EQ(w(SC_I2C_REG_COMMAND, c), SC_OK); }
  void advance(uint32_t ms) {
    for (uint32_t i = 0; i < ms; ++i) sc_i2c_poll(t.get(), ++now);
  }
  Bytes seed() {
    cmd({SC_I2C_CMD_REQUEST_SEED});
    EXPECT_EQ(result(), 0x00);
    return r(SC_I2C_REG_SEED, 16);
  }
  void unlock() {
    const Bytes s = seed();
    ASSERT_EQ(w(SC_I2C_REG_KEY, sc_test::openssl_key(dev.secret.data(), s.data())), SC_OK);
    ASSERT_EQ(result(), 0x00);
    ASSERT_TRUE(flags() & SC_I2C_STATUS_UNLOCKED);
  }
  // Write `data` through the window in 32-byte blocks from offset 0.
  void write_window(const Bytes &data) {
    ASSERT_EQ(w(SC_I2C_REG_WIN_OFFSET, {0, 0}), SC_OK);
    for (size_t pos = 0; pos < data.size(); pos += SC_I2C_BLOCK_MAX) {
      const size_t n = std::min<size_t>(SC_I2C_BLOCK_MAX, data.size() - pos);
      ASSERT_EQ(w(SC_I2C_REG_WIN_DATA, Bytes(data.begin() + static_cast<long>(pos),
                                             data.begin() + static_cast<long>(pos + n))),
                SC_OK);
      ASSERT_EQ(result(), 0x00);
    }
  }
  Bytes read_window(size_t len) {
    EXPECT_EQ(w(SC_I2C_REG_WIN_OFFSET, {0, 0}), SC_OK);
    Bytes out;
    while (out.size() < len) {
      const size_t n = std::min<size_t>(SC_I2C_BLOCK_MAX, len - out.size());
      Bytes b = r(SC_I2C_REG_WIN_DATA, n);
      out.insert(out.end(), b.begin(), b.end());
    }
    return out;
  }
  static Bytes le16(uint16_t v) { return {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8)}; }
  static Bytes commit(uint16_t did, uint16_t len) {
    Bytes c{SC_I2C_CMD_COMMIT_DID};
    for (uint8_t b : le16(did)) c.push_back(b);
    for (uint8_t b : le16(len)) c.push_back(b);
    return c;
  }
};

Bytes image_like(size_t n) {
  Bytes b(n);
  for (size_t i = 0; i < n; ++i) b[i] = static_cast<uint8_t>(i * 13 + 7);
  b[0] = 'S';  // the fake device's "decodes" rule
  return b;
}

TEST(I2cTarget, Identity) {
  I2c d;
  Bytes id = d.r(SC_I2C_REG_ID, 32);
  Bytes want = hex("53 43 01 02 90 01 20 00");  // map 1, image format 2 of 400 bytes
  want.insert(want.end(), d.dev.value[SC_DID_SERIAL_NUMBER].begin(),
              d.dev.value[SC_DID_SERIAL_NUMBER].end());
  want.resize(32, 0xFF);  // past the register's 24 bytes
  EXPECT_EQ(id, want);
  EXPECT_EQ(SC_IMAGE_SIZE, 0x190u);
  EXPECT_EQ(d.r(SC_I2C_REG_FW_VERSION, 6), hex("31 2E 32 2E 33 00"));
  EXPECT_EQ(d.status(), hex("00 00 00 00 00 00 00 00"));
}

TEST(I2cTarget, UnlockWithSeedAndKey) {
  I2c d;
  const Bytes s = d.seed();
  EXPECT_NE(s, Bytes(16, 0));
  EXPECT_EQ(d.flags(), SC_I2C_STATUS_SEED_VALID);
  EXPECT_EQ(d.w(SC_I2C_REG_KEY, Bytes(15, 0)), SC_OK);
  EXPECT_EQ(d.result(), SC_NRC_INCORRECT_LENGTH);
  EXPECT_EQ(d.w(SC_I2C_REG_KEY, sc_test::openssl_key(d.dev.secret.data(), s.data())), SC_OK);
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_EQ(d.flags(), SC_I2C_STATUS_UNLOCKED);
  EXPECT_EQ(d.seed(), Bytes(16, 0));  // unlocked: zero seed, as on CAN
  d.cmd({SC_I2C_CMD_LOCK});
  EXPECT_EQ(d.flags(), 0);
}

TEST(I2cTarget, WrongKeysLockOut) {
  I2c d;
  EXPECT_EQ(d.w(SC_I2C_REG_KEY, Bytes(16, 0)), SC_OK);
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_SEQUENCE_ERROR);  // no seed
  for (int i = 0; i < 3; ++i) {
    d.seed();
    EXPECT_EQ(d.w(SC_I2C_REG_KEY, Bytes(16, 0x77)), SC_OK);
    EXPECT_EQ(d.result(), i < 2 ? SC_NRC_INVALID_KEY : SC_NRC_EXCEEDED_ATTEMPTS);
    EXPECT_EQ(d.status()[3], i < 2 ? i + 1 : 3);
  }
  EXPECT_TRUE(d.flags() & SC_I2C_STATUS_LOCKOUT);
  d.cmd({SC_I2C_CMD_REQUEST_SEED});
  EXPECT_EQ(d.result(), SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED);
  d.advance(SC_UDS_SA_LOCKOUT_MS - 1);
  d.cmd({SC_I2C_CMD_REQUEST_SEED});
  EXPECT_EQ(d.result(), SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED);
  d.advance(1);
  d.unlock();
}

// As on UDS: a second REQUEST_SEED while a seed is pending shows the same seed (two hosts on
// one bus must not void each other's seed), and that seed still admits one key.
TEST(I2cTarget, PendingSeedIsShownAgain) {
  I2c d;
  const Bytes first = d.seed();
  EXPECT_EQ(d.seed(), first);
  EXPECT_EQ(d.w(SC_I2C_REG_KEY, Bytes(16, 0x77)), SC_OK);
  EXPECT_EQ(d.result(), SC_NRC_INVALID_KEY);
  EXPECT_EQ(d.w(SC_I2C_REG_KEY, sc_test::openssl_key(d.dev.secret.data(), first.data())), SC_OK);
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_SEQUENCE_ERROR);  // the seed was used up
  EXPECT_NE(d.seed(), first);
}

// One device, two buses: failed keys on I2C and on CAN count together.
TEST(I2cTarget, LockOutIsSharedWithUds) {
  I2c d;
  std::vector<Bytes> uds_out;
  sc_uds_server_t srv;
  auto send = [](void *ctx, const uint8_t *m, size_t n) -> sc_status_t {
    static_cast<std::vector<Bytes> *>(ctx)->emplace_back(m, m + n);
    return SC_OK;
  };
  sc_uds_config_t c{&d.dev.ops, &d.dev.sa, send, &uds_out};
  ASSERT_EQ(sc_uds_init(&srv, &c, 0), SC_OK);
  for (int i = 0; i < 2; ++i) {
    d.seed();
    d.w(SC_I2C_REG_KEY, Bytes(16, 0x77));
  }
  auto req = [&](const std::string &h) {
    Bytes r = hex(h);
    uds_out.clear();
    sc_uds_request(&srv, r.data(), r.size(), d.now);
    return uds_out.empty() ? Bytes() : uds_out[0];
  };
  req("10 03");
  ASSERT_EQ(req("27 01").size(), 18u);
  EXPECT_EQ(req("27 02 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00"), hex("7F 27 36"));
  d.cmd({SC_I2C_CMD_REQUEST_SEED});
  EXPECT_EQ(d.result(), SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED);
}

TEST(I2cTarget, WindowNeedsUnlock) {
  I2c d;
  EXPECT_EQ(d.w(SC_I2C_REG_WIN_DATA, Bytes(32, 0x11)), SC_OK);
  EXPECT_EQ(d.result(), SC_NRC_SECURITY_ACCESS_DENIED);
  EXPECT_EQ(d.status(), hex("00 33 00 00 00 00 00 00"));  // offset and length unchanged
  d.cmd(I2c::commit(SC_DID_PARAM_IMAGE, 4));
  EXPECT_EQ(d.result(), SC_NRC_SECURITY_ACCESS_DENIED);
  EXPECT_EQ(d.dev.value[SC_DID_PARAM_IMAGE], hex("53 01 02 03"));
}

TEST(I2cTarget, WriteCommitAndReadBackImage) {
  I2c d;
  d.unlock();
  const Bytes img = image_like(SC_IMAGE_SIZE);
  d.cmd({SC_I2C_CMD_CLEAR});
  d.write_window(img);
  const Bytes st = d.status();
  EXPECT_EQ(st[4] | (st[5] << 8), static_cast<int>(SC_IMAGE_SIZE));  // offset
  EXPECT_EQ(st[6] | (st[7] << 8), static_cast<int>(SC_IMAGE_SIZE));  // length
  d.cmd(I2c::commit(SC_DID_PARAM_IMAGE, SC_IMAGE_SIZE));
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_EQ(d.dev.value[SC_DID_PARAM_IMAGE], img);
  // Read back through LOAD_DID and the auto-incrementing window.
  d.cmd({SC_I2C_CMD_CLEAR});
  d.cmd({SC_I2C_CMD_LOAD_DID, 0x00, 0xFD});
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_EQ(d.read_window(SC_IMAGE_SIZE), img);
  EXPECT_EQ(d.r(SC_I2C_REG_WIN_OFFSET, 2), I2c::le16(SC_IMAGE_SIZE));
}

TEST(I2cTarget, CommitRefusals) {
  I2c d;
  d.unlock();
  d.write_window(hex("00 01 02 03"));  // does not "decode"
  d.cmd(I2c::commit(SC_DID_PARAM_IMAGE, 4));
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_OUT_OF_RANGE);
  EXPECT_EQ(d.dev.value[SC_DID_PARAM_IMAGE], hex("53 01 02 03"));  // old one stays
  d.write_window(hex("53 09"));
  d.dev.store_rc = SC_NRC_GENERAL_PROGRAMMING_FAILURE;
  d.cmd(I2c::commit(SC_DID_PARAM_IMAGE, 2));
  EXPECT_EQ(d.result(), SC_NRC_GENERAL_PROGRAMMING_FAILURE);
  d.dev.store_rc = SC_NRC_POSITIVE_RESPONSE;
  d.cmd(I2c::commit(SC_DID_FIELD_BIAS, 11));  // the bias is 12 bytes
  EXPECT_EQ(d.result(), SC_NRC_INCORRECT_LENGTH);
  d.cmd(I2c::commit(SC_DID_PARAM_IMAGE, 0));
  EXPECT_EQ(d.result(), SC_NRC_INCORRECT_LENGTH);
  d.cmd(I2c::commit(SC_DID_SERIAL_NUMBER, 16));  // read-only
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_OUT_OF_RANGE);
  d.cmd(I2c::commit(0x1234, 1));
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_OUT_OF_RANGE);
  d.cmd({SC_I2C_CMD_COMMIT_DID, 0x00, 0xFD});  // arguments missing
  EXPECT_EQ(d.result(), SC_NRC_INCORRECT_LENGTH);
}

TEST(I2cTarget, PendingCommitIsPolled) {
  I2c d;
  d.unlock();
  d.dev.busy_ms = 100;
  d.write_window(hex("53 44 55"));
  d.cmd(I2c::commit(SC_DID_PARAM_IMAGE, 3));
  EXPECT_EQ(d.result(), SC_NRC_RESPONSE_PENDING);
  EXPECT_TRUE(d.flags() & SC_I2C_STATUS_BUSY);
  // While busy, data writes are NACKed (nothing changes); register-pointer writes are fine.
  EXPECT_EQ(d.w(SC_I2C_REG_WIN_DATA, {0xEE}), SC_ERR_BUSY);
  EXPECT_EQ(d.w(SC_I2C_REG_COMMAND, {SC_I2C_CMD_CLEAR}), SC_ERR_BUSY);
  d.advance(99);
  EXPECT_EQ(d.result(), SC_NRC_RESPONSE_PENDING);
  d.advance(1);
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_FALSE(d.flags() & SC_I2C_STATUS_BUSY);
  EXPECT_EQ(d.dev.value[SC_DID_PARAM_IMAGE], hex("53 44 55"));
}

TEST(I2cTarget, Routines) {
  I2c d;
  const Bytes start = {SC_I2C_CMD_ROUTINE, 0x01, 0x01, 0x02, 0x00, 0x0A};
  d.cmd(start);
  EXPECT_EQ(d.result(), SC_NRC_SECURITY_ACCESS_DENIED);
  d.unlock();
  d.cmd({SC_I2C_CMD_ROUTINE, 0x03, 0x01, 0x02});
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_SEQUENCE_ERROR);  // results before start
  d.cmd(start);
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_EQ(d.r(SC_I2C_REG_RESULT, 3), hex("01 00 FF"));
  d.cmd({SC_I2C_CMD_ROUTINE, 0x03, 0x01, 0x02});
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_EQ(d.r(SC_I2C_REG_RESULT, 14), hex("0D 01 01 02 03 04 05 06 07 08 09 0A 0B 0C"));
  d.cmd({SC_I2C_CMD_ROUTINE, 0x02, 0x01, 0x02});
  EXPECT_EQ(d.result(), 0x00);
  d.cmd({SC_I2C_CMD_ROUTINE, 0x04, 0x01, 0x02});
  EXPECT_EQ(d.result(), SC_NRC_SUBFUNCTION_NOT_SUPPORTED);
  d.cmd({SC_I2C_CMD_ROUTINE, 0x01, 0x34, 0x12, 0x00, 0x0A});
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_OUT_OF_RANGE);
  d.cmd({SC_I2C_CMD_ROUTINE, 0x01});
  EXPECT_EQ(d.result(), SC_NRC_INCORRECT_LENGTH);
  d.dev.moving = true;
  d.cmd({SC_I2C_CMD_ROUTINE, 0x01, 0x02, 0x02, 0x00, 0x05});
  EXPECT_EQ(d.result(), SC_NRC_CONDITIONS_NOT_CORRECT);
  // A routine that answers pending finishes from poll with its status record.
  d.dev.moving = false;
  d.dev.busy_ms = 50;
  d.cmd({SC_I2C_CMD_ROUTINE, 0x01, 0x02, 0x02, 0x00, 0x05});
  EXPECT_EQ(d.result(), SC_NRC_RESPONSE_PENDING);
  d.advance(50);
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_EQ(d.r(SC_I2C_REG_RESULT, 2), hex("01 00"));
}

TEST(I2cTarget, ResetAndBadRequests) {
  I2c d;
  d.cmd({SC_I2C_CMD_RESET, 0x01});
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_EQ(d.dev.resets, (std::vector<uint8_t>{1}));
  d.cmd({SC_I2C_CMD_RESET, 0x02});
  EXPECT_EQ(d.result(), SC_NRC_SUBFUNCTION_NOT_SUPPORTED);
  d.cmd({0x7A});
  EXPECT_EQ(d.result(), SC_NRC_SERVICE_NOT_SUPPORTED);
  d.cmd({SC_I2C_CMD_REQUEST_SEED, 0x00});
  EXPECT_EQ(d.result(), SC_NRC_INCORRECT_LENGTH);
  EXPECT_EQ(d.w(SC_I2C_REG_ID, {0x00}), SC_OK);  // read-only register
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_OUT_OF_RANGE);
  EXPECT_EQ(d.w(0x55, {0x00}), SC_OK);
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_OUT_OF_RANGE);
  EXPECT_EQ(d.r(0x55, 4), hex("FF FF FF FF"));
  EXPECT_EQ(d.r(SC_I2C_REG_KEY, 2), hex("FF FF"));  // write-only
  // Bus-level limits: 33 data bytes or an empty transaction are NACKed.
  EXPECT_EQ(d.w(SC_I2C_REG_WIN_DATA, Bytes(33, 0)), SC_ERR_ARG);
  EXPECT_EQ(sc_i2c_write(d.t.get(), nullptr, 0, 0), SC_ERR_ARG);
  uint8_t big[40];
  EXPECT_EQ(sc_i2c_read(d.t.get(), big, 33, 0), 0u);
  EXPECT_EQ(sc_i2c_read(d.t.get(), big, 0, 0), 0u);
}

TEST(I2cTarget, WindowBounds) {
  I2c d;
  d.unlock();
  EXPECT_EQ(d.w(SC_I2C_REG_WIN_OFFSET, I2c::le16(SC_I2C_BUF_SIZE + 1)), SC_OK);
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_OUT_OF_RANGE);
  EXPECT_EQ(d.w(SC_I2C_REG_WIN_OFFSET, {0x01}), SC_OK);
  EXPECT_EQ(d.result(), SC_NRC_INCORRECT_LENGTH);
  EXPECT_EQ(d.w(SC_I2C_REG_WIN_OFFSET, I2c::le16(SC_I2C_BUF_SIZE - 4)), SC_OK);
  EXPECT_EQ(d.w(SC_I2C_REG_WIN_DATA, Bytes(5, 0x12)), SC_OK);  // would cross the end
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_OUT_OF_RANGE);
  EXPECT_EQ(d.w(SC_I2C_REG_WIN_DATA, Bytes(4, 0x12)), SC_OK);
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_EQ(d.r(SC_I2C_REG_WIN_DATA, 4), hex("FF FF FF FF"));  // at the end: nothing left
}

TEST(I2cTarget, LoadDidRules) {
  I2c d;
  d.cmd({SC_I2C_CMD_LOAD_DID, 0x03, 0xFD});  // secure DID, locked
  EXPECT_EQ(d.result(), SC_NRC_SECURITY_ACCESS_DENIED);
  d.cmd({SC_I2C_CMD_LOAD_DID, 0x04, 0xFD});  // the handler refuses
  EXPECT_EQ(d.result(), SC_NRC_CONDITIONS_NOT_CORRECT);
  d.cmd({SC_I2C_CMD_LOAD_DID, 0x34, 0x12});
  EXPECT_EQ(d.result(), SC_NRC_REQUEST_OUT_OF_RANGE);
  d.cmd({SC_I2C_CMD_LOAD_DID, 0x01, 0xFD});
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_EQ(d.read_window(4), hex("01 00 00 00"));
  d.unlock();
  d.cmd({SC_I2C_CMD_LOAD_DID, 0x03, 0xFD});
  EXPECT_EQ(d.result(), 0x00);
  EXPECT_EQ(d.read_window(2), hex("5E C2"));
  // Regression: the window is readable without unlock, so locking must drop a secure DID's
  // data, and a shorter load must not leave an earlier load's bytes behind it.
  d.cmd({SC_I2C_CMD_LOCK});
  EXPECT_EQ(d.read_window(4), hex("FF FF FF FF"));
  EXPECT_EQ(d.status()[6], 0);               // buffer length 0
  d.cmd({SC_I2C_CMD_LOAD_DID, 0x8C, 0xF1});  // 16-byte serial
  d.cmd({SC_I2C_CMD_LOAD_DID, 0x95, 0xF1});  // 5-byte version
  EXPECT_EQ(d.read_window(8), hex("31 2E 32 2E 33 FF FF FF"));
}

TEST(I2cTarget, UnlockLapsesWhenIdle) {
  I2c d;
  d.unlock();
  d.advance(SC_UDS_S3_MS - 1);
  EXPECT_TRUE(d.flags() & SC_I2C_STATUS_UNLOCKED);  // this read is traffic: timer restarts
  d.advance(SC_UDS_S3_MS - 1);
  EXPECT_TRUE(d.flags() & SC_I2C_STATUS_UNLOCKED);
  d.advance(SC_UDS_S3_MS);
  EXPECT_FALSE(d.flags() & SC_I2C_STATUS_UNLOCKED);
  EXPECT_EQ(d.w(SC_I2C_REG_WIN_DATA, {1}), SC_OK);
  EXPECT_EQ(d.result(), SC_NRC_SECURITY_ACCESS_DENIED);
}

}  // namespace
