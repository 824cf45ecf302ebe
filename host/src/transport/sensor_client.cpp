// strapcal host — SensorClient over UDS and over the I2C register map.
#include "transport/sensor_client.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "sc/le.h"
#include "sc/protocol.h"
#include "sc/wire.h"

namespace sc::transport {

DeviceStatus parse_status(const std::vector<std::uint8_t> &b) {
  sc_status_record_t r;
  const sc_status_t st = sc_status_record_decode(b.data(), b.size(), &r);
  if (st != SC_OK)
    throw TransportError("unexpected status record (" + std::to_string(b.size()) + " bytes, " +
                         sc_status_str(st) + "): is the firmware newer than this tool?");
  return r;
}

RoutineRecord parse_routine_record(const std::vector<std::uint8_t> &b) {
  sc_routine_record_t r;
  if (sc_routine_record_decode(b.data(), b.size(), &r) != SC_OK)
    throw TransportError("unexpected routine status record (" + std::to_string(b.size()) +
                         " bytes, expected " + std::to_string(SC_ROUTINE_RECORD_LEN) + ")");
  return r;
}

std::string explain(const NrcError &e, const std::string &what) {
  const std::string head = "cannot " + what + ": ";
  switch (e.nrc()) {
    case SC_NRC_INVALID_KEY: return "security access denied: is this the device's key file?";
    case SC_NRC_EXCEEDED_ATTEMPTS:
      return "security access denied and now locked for " +
             std::to_string(SC_UDS_SA_LOCKOUT_MS / 1000) +
             " s after 3 wrong keys: check the key file, then retry";
    case SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED:
      return "security access is locked after wrong keys (the lock-out, or the power-up delay "
             "of a device restarted after a wrong key): wait " +
             std::to_string(SC_UDS_SA_LOCKOUT_MS / 1000) + " s and retry with the right key file";
    case SC_NRC_SECURITY_ACCESS_DENIED:
      return head + "the device is locked (securityAccessDenied): pass --key-file";
    case SC_NRC_REQUEST_OUT_OF_RANGE:
      return head + "the device rejected the request as out of range (requestOutOfRange): " +
             (e.sid() == SC_UDS_SID_WRITE_DID
                  ? "the parameter image is invalid (magic, version, length, CRC or ranges); "
                    "nothing was changed"
                  : "check the arguments");
    case SC_NRC_GENERAL_PROGRAMMING_FAILURE:
      return head +
             "the device could not write its flash (generalProgrammingFailure): the old "
             "parameters stay active; retry, and replace the unit if it persists";
    case SC_NRC_CONDITIONS_NOT_CORRECT:
      return head + "the device refused (conditionsNotCorrect): " +
             (e.sid() == SC_UDS_SID_ROUTINE_CONTROL
                  ? "keep the sensor still (and calibrated) before starting"
              : e.sid() == SC_UDS_SID_READ_DID ? "no parameter image stored on the device yet"
                                               : "the device is busy (another client may be "
                                                 "writing to it); retry in a moment");
    case SC_NRC_BUSY_REPEAT_REQUEST:
      return head + "the device is busy (another client may be using it): retry in a moment";
    case SC_NRC_REQUEST_SEQUENCE_ERROR:
      return head + "request out of sequence (requestSequenceError): start the routine first";
    case SC_NRC_SERVICE_NOT_SUPPORTED:
    case SC_NRC_SUBFUNCTION_NOT_SUPPORTED:
      return head + "the device does not support this (" + nrc_name(e.nrc()) +
             "): is it a strapcal sensor with matching firmware?";
    case SC_NRC_SERVICE_NOT_SUPPORTED_IN_SESSION:
    case SC_NRC_SUBFUNCTION_NOT_SUPPORTED_IN_SESSION:
      return head + "not allowed in the device's session (" + nrc_name(e.nrc()) +
             "): did the session time out? retry";
    case SC_NRC_INCORRECT_LENGTH:
      return head +
             "the device rejected the message length: tool and firmware protocol "
             "versions differ";
    default: return head + e.what();
  }
}

namespace {

class UdsSensor final : public SensorClient {
 public:
  explicit UdsSensor(std::unique_ptr<MessageLink> link) : link_(std::move(link)), uds_(*link_) {}
  std::vector<std::uint8_t> read_did(std::uint16_t did) override { return uds_.read_did(did); }
  void unlock(const std::vector<std::uint8_t> &secret, bool programming) override {
    uds_.session(SC_UDS_SESSION_EXTENDED);
    if (programming) uds_.session(SC_UDS_SESSION_PROGRAMMING);
    uds_.unlock(secret);
  }
  void write_did(std::uint16_t did, const std::vector<std::uint8_t> &data,
                 const Progress &progress) override {
    if (progress) progress(0, data.size());
    uds_.write_did(did, data);
    if (progress) progress(data.size(), data.size());
  }
  std::vector<std::uint8_t> routine(std::uint8_t sub, std::uint16_t rid,
                                    const std::vector<std::uint8_t> &option) override {
    return uds_.routine(sub, rid, option);
  }
  void reset() override { uds_.ecu_reset(SC_UDS_RESET_HARD); }
  void keep_alive() override { uds_.keep_alive(); }
  std::string peer() const override { return link_->peer(); }
  FrameStats stats() const override { return link_->stats(); }

 private:
  std::unique_ptr<MessageLink> link_;
  UdsClient uds_;
};

// The I2C register map (sc/protocol.h, docs/protocol.md "I2C register map"). A command's
// outcome is STATUS.result, an NRC wire value; 0x78 means busy: poll STATUS.
class I2cSensor final : public SensorClient {
 public:
  explicit I2cSensor(std::unique_ptr<I2cBus> bus) : bus_(std::move(bus)) {
    std::uint8_t id[SC_I2C_ID_LEN];
    read(SC_I2C_REG_ID, id, sizeof id);
    if (id[0] != SC_I2C_ID_MAGIC0 || id[1] != SC_I2C_ID_MAGIC1)
      throw TransportError("the I2C target " + bus_->peer() +
                           " is not a strapcal sensor (no 'SC' identity)");
    if (id[2] != SC_I2C_MAP_VERSION)
      throw TransportError("I2C register map version " + std::to_string(id[2]) + " of " +
                           bus_->peer() + " is not supported by this tool");
  }
  std::vector<std::uint8_t> read_did(std::uint16_t did) override {
    const std::uint8_t cmd[3] = {SC_I2C_CMD_LOAD_DID, static_cast<std::uint8_t>(did & 0xFF),
                                 static_cast<std::uint8_t>(did >> 8)};
    const auto st = command(cmd, sizeof cmd, SC_UDS_SID_READ_DID);
    const std::size_t len = sc_le_get16(st.data() + 6);
    set_offset(0);
    std::vector<std::uint8_t> out(len);
    for (std::size_t off = 0; off < len; off += SC_I2C_BLOCK_MAX) {
      const std::size_t n = std::min<std::size_t>(SC_I2C_BLOCK_MAX, len - off);
      read(SC_I2C_REG_WIN_DATA, out.data() + off, n);
    }
    return out;
  }
  void unlock(const std::vector<std::uint8_t> &secret, bool) override {
    const std::uint8_t cmd[1] = {SC_I2C_CMD_REQUEST_SEED};
    (void)command(cmd, 1, SC_UDS_SID_SECURITY_ACCESS);
    std::vector<std::uint8_t> seed(SC_UDS_SEED_LEN);
    read(SC_I2C_REG_SEED, seed.data(), seed.size());
    bool zero = true;
    for (auto b : seed) zero = zero && b == 0;
    if (zero) return;  // already unlocked
    const auto key = compute_key(secret, seed);
    bus_->write_block(SC_I2C_REG_KEY, key.data(), key.size());
    (void)finish(SC_UDS_SID_SECURITY_ACCESS);
  }
  void write_did(std::uint16_t did, const std::vector<std::uint8_t> &data,
                 const Progress &progress) override {
    const std::uint8_t clr[1] = {SC_I2C_CMD_CLEAR};
    (void)command(clr, 1, SC_UDS_SID_WRITE_DID);
    set_offset(0);
    for (std::size_t off = 0; off < data.size(); off += SC_I2C_BLOCK_MAX) {
      const std::size_t n = std::min<std::size_t>(SC_I2C_BLOCK_MAX, data.size() - off);
      bus_->write_block(SC_I2C_REG_WIN_DATA, data.data() + off, n);
      (void)finish(SC_UDS_SID_WRITE_DID);
      if (progress) progress(off + n, data.size());
    }
    const std::uint8_t cmd[5] = {SC_I2C_CMD_COMMIT_DID, static_cast<std::uint8_t>(did & 0xFF),
                                 static_cast<std::uint8_t>(did >> 8),
                                 static_cast<std::uint8_t>(data.size() & 0xFF),
                                 static_cast<std::uint8_t>(data.size() >> 8)};
    (void)command(cmd, sizeof cmd, SC_UDS_SID_WRITE_DID);
  }
  std::vector<std::uint8_t> routine(std::uint8_t sub, std::uint16_t rid,
                                    const std::vector<std::uint8_t> &option) override {
    std::vector<std::uint8_t> cmd = {SC_I2C_CMD_ROUTINE, sub, static_cast<std::uint8_t>(rid & 0xFF),
                                     static_cast<std::uint8_t>(rid >> 8)};
    cmd.insert(cmd.end(), option.begin(), option.end());
    (void)command(cmd.data(), cmd.size(), SC_UDS_SID_ROUTINE_CONTROL);
    std::uint8_t r[SC_I2C_BLOCK_MAX];
    read(SC_I2C_REG_RESULT, r, sizeof r);
    const std::size_t n = std::min<std::size_t>(r[0], SC_I2C_BLOCK_MAX - 1);
    return std::vector<std::uint8_t>(r + 1, r + 1 + n);
  }
  void reset() override {
    const std::uint8_t cmd[2] = {SC_I2C_CMD_RESET, SC_UDS_RESET_HARD};
    bus_->write_block(SC_I2C_REG_COMMAND, cmd, sizeof cmd);
    // A resetting target NACKs until it is up again; one that answers at once either refused
    // the reset (STATUS.result) or has already rebooted (result 0 after its init).
    std::uint8_t st[SC_I2C_STATUS_LEN];
    bool answered = false;
    try {
      read(SC_I2C_REG_STATUS, st, sizeof st);
      answered = true;
    } catch (const TransportError &) {
    }
    if (answered && st[2] == SC_I2C_CMD_RESET && st[1] != SC_NRC_POSITIVE_RESPONSE &&
        st[1] != SC_NRC_RESPONSE_PENDING)
      throw NrcError(SC_UDS_SID_ECU_RESET, st[1],
                     std::string("the device answered ") + nrc_name(st[1]) + " on " + peer());
    const std::int64_t deadline = now_ms() + 3000;
    for (;;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      try {
        std::uint8_t id[SC_I2C_ID_LEN];
        read(SC_I2C_REG_ID, id, sizeof id);
        return;
      } catch (const TransportError &) {
        if (now_ms() > deadline)
          throw TransportError("the sensor at " + peer() + " did not come back after its reset");
      }
    }
  }
  void keep_alive() override {
    std::uint8_t st[SC_I2C_STATUS_LEN];
    read(SC_I2C_REG_STATUS, st, sizeof st);
  }
  std::string peer() const override { return bus_->peer(); }

 private:
  void read(std::uint8_t reg, std::uint8_t *out, std::size_t n) { bus_->read_block(reg, out, n); }
  void set_offset(std::uint16_t off) {
    std::uint8_t b[2];
    sc_le_put16(b, off);
    bus_->write_block(SC_I2C_REG_WIN_OFFSET, b, 2);
    (void)finish(SC_UDS_SID_READ_DID);
  }
  std::vector<std::uint8_t> command(const std::uint8_t *cmd, std::size_t n, std::uint8_t sid) {
    bus_->write_block(SC_I2C_REG_COMMAND, cmd, n);
    return finish(sid);
  }
  // Polls STATUS until the result is final; throws NrcError for an NRC.
  std::vector<std::uint8_t> finish(std::uint8_t sid) {
    std::vector<std::uint8_t> st(SC_I2C_STATUS_LEN);
    for (;;) {
      read(SC_I2C_REG_STATUS, st.data(), st.size());
      const std::uint8_t result = st[1];
      if (result == SC_NRC_POSITIVE_RESPONSE) return st;
      if (result != SC_NRC_RESPONSE_PENDING)
        throw NrcError(sid, result,
                       std::string("the device answered ") + nrc_name(result) + " on " + peer());
      // Busy (0x78): a routine window can take minutes. The target keeps answering STATUS
      // meanwhile; a target that stops answering makes the bus transfer throw.
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::unique_ptr<I2cBus> bus_;
};

}  // namespace

std::unique_ptr<SensorClient> open_sensor(const PortUri &port) {
  if (port.is_can_like() || port.kind == PortUri::Kind::DroneCan)
    return std::make_unique<UdsSensor>(open_message_link(port));  // DroneCAN: refused there
  return std::make_unique<I2cSensor>(open_i2c_bus(port));
}

std::unique_ptr<SensorClient> open_sensor_over(std::unique_ptr<MessageLink> link) {
  return std::make_unique<UdsSensor>(std::move(link));
}

}  // namespace sc::transport
