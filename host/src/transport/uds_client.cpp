// strapcal host — UDS client (transport/uds_client.hpp).
#include "transport/uds_client.hpp"

#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <cctype>
#include <cstdio>

#include "io/files.hpp"

namespace sc::transport {

const char *nrc_name(std::uint8_t nrc) { return sc_nrc_name(nrc); }

std::vector<std::uint8_t> compute_key(const std::vector<std::uint8_t> &secret,
                                      const std::vector<std::uint8_t> &seed) {
  unsigned char mac[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (HMAC(EVP_sha256(), secret.data(), static_cast<int>(secret.size()), seed.data(), seed.size(),
           mac, &len) == nullptr ||
      len < SC_UDS_KEY_LEN)
    throw sc::Error(sc::ErrorCode::Internal, "HMAC-SHA256 failed (OpenSSL)");
  return std::vector<std::uint8_t>(mac, mac + SC_UDS_KEY_LEN);
}

std::vector<std::uint8_t> load_key_file(const std::string &path) {
  const std::string text = sc::read_file_text(path);
  std::string hex;
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) continue;
    if (!std::isxdigit(static_cast<unsigned char>(c)))
      throw sc::Error(path + ": a key file holds 32 hex characters (the 16-byte device secret)");
    hex += c;
  }
  if (hex.size() != 2 * SC_UDS_SECRET_LEN)
    throw sc::Error(path + ": a key file holds 32 hex characters (the 16-byte device secret), " +
                    "found " + std::to_string(hex.size()));
  std::vector<std::uint8_t> key(SC_UDS_SECRET_LEN);
  for (std::size_t i = 0; i < key.size(); ++i)
    key[i] = static_cast<std::uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
  return key;
}

namespace {
std::string hex2(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%02X", v);
  return b;
}

// Bytes of the request a positive response echoes after its SID (ISO 14229-1: the
// sub-function of 0x10/0x11/0x27/0x3E, the DID of 0x22 (single) and 0x2E, sub-function and
// routine id of 0x31). Testers on one bus share the identifiers, so a response is ours only
// when its echo matches: another tester's seed response must not pass for the answer to our
// key, nor its session response for ours.
std::size_t echo_len(std::uint8_t sid, std::size_t req_len) {
  switch (sid) {
    case SC_UDS_SID_SESSION_CONTROL:
    case SC_UDS_SID_ECU_RESET:
    case SC_UDS_SID_SECURITY_ACCESS:
    case SC_UDS_SID_TESTER_PRESENT: return 1;
    case SC_UDS_SID_READ_DID: return req_len == 3 ? 2 : 0;
    case SC_UDS_SID_WRITE_DID: return 2;
    case SC_UDS_SID_ROUTINE_CONTROL: return 3;
    default: return 0;
  }
}

bool echoes(const std::vector<std::uint8_t> &req, const std::vector<std::uint8_t> &rsp) {
  const std::size_t n = echo_len(req.at(0), req.size());
  if (req.size() < 1 + n) return false;
  if (rsp.size() < 1 + n) return true;  // too short to be anyone's: the caller reports it
  for (std::size_t i = 1; i <= n; ++i) {
    // The suppress-positive-response bit is not echoed.
    const std::uint8_t mask =
        i == 1 && req[0] != SC_UDS_SID_READ_DID && req[0] != SC_UDS_SID_WRITE_DID ? 0x7F : 0xFF;
    if ((req[i] & mask) != (rsp[i] & mask)) return false;
  }
  return true;
}
}  // namespace

std::vector<std::uint8_t> UdsClient::exchange(const std::vector<std::uint8_t> &req,
                                              bool suppressed) {
  // Whatever is already queued cannot answer the request not yet sent: a late answer of ours,
  // or (testers on one bus share the identifiers) an answer to another tester's request. Drop
  // it now, or it could pass for our answer (two seed responses look alike).
  std::vector<std::uint8_t> stale;
  while (link_.recv(stale, 1)) foreign_ = true;
  link_.send(req);
  last_tx_ms_ = now_ms();
  const std::uint8_t sid = req.at(0);
  int timeout = p2_ms;
  bool pending = false;  // a responsePending (0x78) for this service was seen
  for (;;) {
    std::vector<std::uint8_t> rsp;
    if (!link_.recv(rsp, timeout)) {
      if (suppressed) return {};
      if (foreign_)  // the device is serving another client: as good as a refusal
        throw TransportError("no response from " + link_.peer() +
                                 " to this client, but answers to another tester's requests: "
                                 "another client holds the device's session; wait until it has "
                                 "finished and retry",
                             ErrorCode::DeviceRefused);
      throw TransportError("no response from " + link_.peer() +
                           ": is the sensor powered and the bitrate right?");
    }
    if (rsp.empty()) continue;
    if (rsp[0] == SC_UDS_NEGATIVE_RESPONSE && rsp.size() >= 3 && rsp[1] == sid) {
      if (rsp[2] == SC_NRC_RESPONSE_PENDING) {
        if (on_pending) on_pending();
        timeout = p2_star_ms;
        pending = true;
        continue;
      }
      // While our request is pending the device answers every new request with
      // busyRepeatRequest, never the pending one: after our 0x78 a 0x21 is another tester's.
      if (pending && rsp[2] == SC_NRC_BUSY_REPEAT_REQUEST) {
        foreign_ = true;
        continue;
      }
      throw NrcError(sid, rsp[2],
                     std::string("the device answered ") + nrc_name(rsp[2]) + " (" + hex2(rsp[2]) +
                         ") to service " + hex2(sid),
                     foreign_);
    }
    if (rsp[0] == static_cast<std::uint8_t>(sid + SC_UDS_POSITIVE_OFFSET) && echoes(req, rsp))
      return rsp;
    // Anything else is not ours: a late answer to an earlier request, or another tester's.
    foreign_ = true;
  }
}

std::vector<std::uint8_t> UdsClient::request(const std::vector<std::uint8_t> &req) {
  return exchange(req, false);
}

void UdsClient::request_suppressed(const std::vector<std::uint8_t> &req) {
  const int saved = p2_ms;
  p2_ms = static_cast<int>(SC_UDS_P2_MS) * 4;
  try {
    (void)exchange(req, true);
  } catch (...) {
    p2_ms = saved;
    throw;
  }
  p2_ms = saved;
}

void UdsClient::session(std::uint8_t type) {
  const auto rsp = request({SC_UDS_SID_SESSION_CONTROL, type});
  if (rsp.size() < 2)
    throw TransportError("malformed DiagnosticSessionControl response from " + link_.peer());
}

bool UdsClient::unlock(const std::vector<std::uint8_t> &secret) {
  const auto rsp = request({SC_UDS_SID_SECURITY_ACCESS, SC_UDS_SA_REQUEST_SEED});
  if (rsp.size() != 2 + SC_UDS_SEED_LEN || rsp[1] != SC_UDS_SA_REQUEST_SEED)
    throw TransportError("malformed seed from " + link_.peer());
  std::vector<std::uint8_t> seed(rsp.begin() + 2, rsp.end());
  bool zero = true;
  for (auto b : seed) zero = zero && b == 0;
  if (zero) return false;  // already unlocked (ISO 14229-1 §10.4)
  std::vector<std::uint8_t> req = {SC_UDS_SID_SECURITY_ACCESS, SC_UDS_SA_SEND_KEY};
  const auto key = compute_key(secret, seed);
  req.insert(req.end(), key.begin(), key.end());
  (void)request(req);
  return true;
}

std::vector<std::uint8_t> UdsClient::read_did(std::uint16_t did) {
  const auto rsp = request({SC_UDS_SID_READ_DID, static_cast<std::uint8_t>(did >> 8),
                            static_cast<std::uint8_t>(did & 0xFF)});
  if (rsp.size() < 3 || ((rsp[1] << 8) | rsp[2]) != did)
    throw TransportError("malformed ReadDataByIdentifier response from " + link_.peer());
  return std::vector<std::uint8_t>(rsp.begin() + 3, rsp.end());
}

void UdsClient::write_did(std::uint16_t did, const std::vector<std::uint8_t> &data) {
  std::vector<std::uint8_t> req = {SC_UDS_SID_WRITE_DID, static_cast<std::uint8_t>(did >> 8),
                                   static_cast<std::uint8_t>(did & 0xFF)};
  req.insert(req.end(), data.begin(), data.end());
  const auto rsp = request(req);
  if (rsp.size() != 3 || rsp[1] != req[1] || rsp[2] != req[2])
    throw TransportError("malformed WriteDataByIdentifier response from " + link_.peer());
}

std::vector<std::uint8_t> UdsClient::routine(std::uint8_t sub, std::uint16_t rid,
                                             const std::vector<std::uint8_t> &option) {
  std::vector<std::uint8_t> req = {SC_UDS_SID_ROUTINE_CONTROL, sub,
                                   static_cast<std::uint8_t>(rid >> 8),
                                   static_cast<std::uint8_t>(rid & 0xFF)};
  req.insert(req.end(), option.begin(), option.end());
  const auto rsp = request(req);
  if (rsp.size() < 4 || rsp[1] != sub || rsp[2] != req[2] || rsp[3] != req[3])
    throw TransportError("malformed RoutineControl response from " + link_.peer());
  return std::vector<std::uint8_t>(rsp.begin() + 4, rsp.end());
}

void UdsClient::ecu_reset(std::uint8_t type) {
  const auto rsp = request({SC_UDS_SID_ECU_RESET, type});
  if (rsp.size() < 2 || rsp[1] != type)
    throw TransportError("malformed ECUReset response from " + link_.peer());
}

void UdsClient::tester_present() {
  request_suppressed({SC_UDS_SID_TESTER_PRESENT, 0x00 | SC_UDS_SUPPRESS_POS_RSP});
}

void UdsClient::keep_alive() {
  if (now_ms() - last_tx_ms_ > 2000) tester_present();
}

}  // namespace sc::transport
