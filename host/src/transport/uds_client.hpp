// strapcal host — UDS client (ISO 14229-1) over a MessageLink: sessions, SecurityAccess with the
// HMAC key (OpenSSL), DIDs, routines, ECU reset, TesterPresent; responsePending (0x78) handled
// with the P2*server timeout.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sc/protocol.h"
#include "sc/wire.h"
#include "transport/link.hpp"

namespace sc::transport {

// A negative response. what() is one line; nrc()/sid() for callers that act on the code.
class NrcError : public TransportError {
 public:
  NrcError(std::uint8_t sid, std::uint8_t nrc, const std::string &what, bool other_client = false)
      : TransportError(what, ErrorCode::DeviceRefused),
        sid_(sid),
        nrc_(nrc),
        other_client_(other_client) {}
  std::uint8_t sid() const { return sid_; }
  std::uint8_t nrc() const { return nrc_; }
  // Responses to another tester's requests were seen on the link before this NRC: another
  // client is talking to the device at the same time.
  bool other_client() const { return other_client_; }

 private:
  std::uint8_t sid_, nrc_;
  bool other_client_;
};

// ISO 14229-1 annex A name of an NRC ("securityAccessDenied"): sc_nrc_name of sc/wire.h, the
// table the device uses too.
const char *nrc_name(std::uint8_t nrc);

// The key for a seed: the first SC_UDS_KEY_LEN bytes of HMAC-SHA256(secret, seed) (OpenSSL).
std::vector<std::uint8_t> compute_key(const std::vector<std::uint8_t> &secret,
                                      const std::vector<std::uint8_t> &seed);
// Reads a key file: 16 bytes as 32 hex characters (whitespace around them allowed).
std::vector<std::uint8_t> load_key_file(const std::string &path);

class UdsClient {
 public:
  explicit UdsClient(MessageLink &link) : link_(link) {}

  // Timeouts: P2client = P2server (50 ms) + transport margin; P2*client after each 0x78.
  int p2_ms = 1000;
  int p2_star_ms = static_cast<int>(SC_UDS_P2_STAR_MS) + 1000;
  // Called for every 0x78 (e.g. to draw a spinner).
  std::function<void()> on_pending;

  // One request -> its final positive response (0x78 handled). Throws NrcError on a negative
  // response and TransportError on a timeout ("no response from 0x7E8 on can0: ...").
  std::vector<std::uint8_t> request(const std::vector<std::uint8_t> &req);
  // A request with the suppress-positive-response bit set: only an NRC can come back, which
  // is reported; silence within P2 is success.
  void request_suppressed(const std::vector<std::uint8_t> &req);

  void session(std::uint8_t type);
  // requestSeed + sendKey with the key computed from secret. Returns false when the device
  // was already unlocked (zero seed).
  bool unlock(const std::vector<std::uint8_t> &secret);
  std::vector<std::uint8_t> read_did(std::uint16_t did);
  void write_did(std::uint16_t did, const std::vector<std::uint8_t> &data);
  // RoutineControl; returns the routine status record.
  std::vector<std::uint8_t> routine(std::uint8_t sub, std::uint16_t rid,
                                    const std::vector<std::uint8_t> &option = {});
  void ecu_reset(std::uint8_t type);
  void tester_present();
  // Sends TesterPresent when nothing was sent for more than 2 s (keeps a non-default session).
  void keep_alive();

  MessageLink &link() { return link_; }

 private:
  std::vector<std::uint8_t> exchange(const std::vector<std::uint8_t> &req, bool suppressed);
  MessageLink &link_;
  std::int64_t last_tx_ms_ = 0;
  bool foreign_ = false;  // a response to another tester's request was seen
};

}  // namespace sc::transport
