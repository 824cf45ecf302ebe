// UDS server (ISO 14229-1) of firmware/core: golden request -> response byte vectors for every
// service, sub-function and NRC path, run against a fake device (test_uds_fake.hpp).
//
// A scenario is a table of steps {time_ms, request, expected responses}. Before each step the
// server is polled every millisecond up to time_ms; every response emitted by those polls and
// by the request must match, in order ("|" separates responses, "" = none).
// Tokens: SEED in a response matches 16 nonzero bytes and remembers them; KEY / BADKEY in a
// request expand to the right key for the remembered seed (computed with OpenSSL) / a wrong one.
// POLL as request means "only poll".
#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "test_uds_fake.hpp"

extern "C" {
#include "sc/uds.h"
}

namespace {

using sc_test::Bytes;
using sc_test::FakeDevice;
using sc_test::hex;
using sc_test::to_hex;

struct Step {
  uint32_t t_ms;
  std::string req;
  std::string resp;
};

struct Harness {
  uint32_t now = 0;
  FakeDevice dev{&now};
  sc_uds_server_t srv{};
  std::vector<Bytes> out;
  int busy_sends = 0;  // the next n sends answer SC_ERR_BUSY
  Bytes seed;

  static sc_status_t send(void *ctx, const uint8_t *msg, size_t len) {
    auto *h = static_cast<Harness *>(ctx);
    if (h->busy_sends > 0) {
      --h->busy_sends;
      return SC_ERR_BUSY;
    }
    h->out.emplace_back(msg, msg + len);
    return SC_OK;
  }
  Harness() {
    sc_uds_config_t c{&dev.ops, &dev.sa, &Harness::send, this};
    if (sc_uds_init(&srv, &c, 0) != SC_OK) throw std::runtime_error("init");
  }
  Bytes expand(const std::string &req) {
    std::istringstream in(req);
    std::string tok;
    Bytes v;
    while (in >> tok) {
      if (tok == "KEY" || tok == "BADKEY") {
        Bytes k = sc_test::openssl_key(dev.secret.data(), seed.data());
        if (tok == "BADKEY") k[5] ^= 0x10;
        v.insert(v.end(), k.begin(), k.end());
      } else {
        Bytes b = hex(tok);
        v.insert(v.end(), b.begin(), b.end());
      }
    }
    return v;
  }
  // Compare one response against its pattern (SEED handled).
  ::testing::AssertionResult match(const std::string &pattern, const Bytes &got) {
    std::istringstream in(pattern);
    std::string tok;
    size_t pos = 0;
    while (in >> tok) {
      if (tok == "SEED") {
        if (got.size() < pos + 16) return ::testing::AssertionFailure() << "short seed";
        Bytes s(got.begin() + static_cast<long>(pos), got.begin() + static_cast<long>(pos) + 16);
        if (s == Bytes(16, 0)) return ::testing::AssertionFailure() << "zero seed";
        seed = s;
        pos += 16;
      } else {
        Bytes b = hex(tok);
        for (uint8_t x : b) {
          if (pos >= got.size() || got[pos] != x)
            return ::testing::AssertionFailure()
                   << "expected " << pattern << " got " << to_hex(got);
          ++pos;
        }
      }
    }
    if (pos != got.size())
      return ::testing::AssertionFailure() << "expected " << pattern << " got " << to_hex(got);
    return ::testing::AssertionSuccess();
  }
  void run(const std::vector<Step> &steps) {
    for (size_t i = 0; i < steps.size(); ++i) {
      const Step &s = steps[i];
      out.clear();
      while (now < s.t_ms) {
        ++now;
        sc_uds_poll(&srv, now);
      }
      if (s.req != "POLL") {
        const Bytes r = expand(s.req);
        sc_uds_request(&srv, r.data(), r.size(), now);
      }
      std::vector<std::string> want;
      std::string rest = s.resp;
      while (!rest.empty()) {
        const size_t bar = rest.find('|');
        want.push_back(rest.substr(0, bar));
        rest = bar == std::string::npos ? "" : rest.substr(bar + 1);
      }
      ASSERT_EQ(out.size(), want.size())
          << "step " << i << " at " << s.t_ms << " ms: " << s.req << " -> "
          << (out.empty() ? std::string("(none)") : to_hex(out[0]));
      for (size_t k = 0; k < want.size(); ++k)
        ASSERT_TRUE(match(want[k], out[k])) << "step " << i << " (" << s.req << ")";
    }
  }
};

const std::string kSerial = "53 43 2D 54 45 53 54 2D 30 30 30 30 30 30 30 31";
const std::string kVersion = "31 2E 32 2E 33";
const std::string kBias = "01 02 03 04 05 06 07 08 09 0A 0B 0C";
const std::string kZeros16 = "00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00";
const std::string kExt = "50 03 00 32 01 F4";

// Enter the extended session and unlock (the prelude of the secured scenarios).
std::vector<Step> unlocked(uint32_t t = 0) {
  return {{t, "10 03", kExt}, {t, "27 01", "67 01 SEED"}, {t, "27 02 KEY", "67 02"}};
}

std::vector<Step> cat(std::vector<Step> a, const std::vector<Step> &b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(UdsGolden, DiagnosticSessionControl) {
  Harness h;
  h.run({
      {0, "10 01", "50 01 00 32 01 F4"},
      {0, "10 02", "7F 10 7E"},  // programming only from extended/programming
      {0, "10 03", "50 03 00 32 01 F4"},
      {0, "10 02", "50 02 00 32 01 F4"},
      {0, "10 83", ""},  // suppressPosRsp: extended, no answer
      {0, "10 00", "7F 10 12"},
      {0, "10 04", "7F 10 12"},
      {0, "10 7F", "7F 10 12"},
      {0, "10 84", "7F 10 12"},  // negative responses are never suppressed
      {0, "10", "7F 10 13"},
      {0, "10 03 00", "7F 10 13"},
      {0, "10 81", ""},
      {0, "27 01", "7F 27 7F"},  // back in default: SecurityAccess not available
  });
  EXPECT_EQ(sc_uds_session(&h.srv), SC_UDS_SESSION_DEFAULT);
  EXPECT_EQ(h.dev.sessions, (std::vector<uint8_t>{3, 2, 3, 1}));
}

TEST(UdsGolden, EcuReset) {
  Harness h;
  h.run({
      {0, "11 01", "51 01"},
      {0, "11 03", "51 03"},
      {0, "11 81", ""},
      {0, "11 02", "7F 11 12"},  // keyOffOnReset not supported
      {0, "11 04", "7F 11 12"},
      {0, "11", "7F 11 13"},
      {0, "11 01 00", "7F 11 13"},
  });
  EXPECT_EQ(h.dev.resets, (std::vector<uint8_t>{1, 3, 1}));
  h.dev.reset_rc = SC_NRC_CONDITIONS_NOT_CORRECT;  // e.g. a flash write in progress
  h.run({{0, "11 01", "7F 11 22"}, {0, "11 81", "7F 11 22"}});
  EXPECT_EQ(h.dev.resets.size(), 3u);
}

TEST(UdsGolden, UnsupportedServices) {
  Harness h;
  h.run({
      {0, "19 02 FF", "7F 19 11"},
      {0, "14 FF FF FF", "7F 14 11"},
      {0, "34 00 44 00 00 00 00 00 00 01 30", "7F 34 11"},
      {0, "85 02", "7F 85 11"},
      {0, "62", "7F 62 11"},
  });
}

TEST(UdsGolden, TesterPresent) {
  Harness h;
  h.run({
      {0, "3E 00", "7E 00"},
      {0, "3E 80", ""},
      {0, "3E 01", "7F 3E 12"},
      {0, "3E 81", "7F 3E 12"},
      {0, "3E", "7F 3E 13"},
      {0, "3E 00 00", "7F 3E 13"},
  });
}

TEST(UdsGolden, SecurityAccessUnlock) {
  Harness h;
  h.run({
      {0, "27 01", "7F 27 7F"},
      {0, "27 02 " + kZeros16, "7F 27 7F"},
      {0, "10 03", kExt},
      {0, "27", "7F 27 13"},
      {0, "27 03", "7F 27 12"},  // only level 1
      {0, "27 11", "7F 27 12"},
      {0, "27 01 00", "7F 27 13"},
      {0, "27 02 " + kZeros16, "7F 27 24"},  // key without a seed
      {0, "27 01", "67 01 SEED"},
      {0, "27 02 00 00", "7F 27 13"},  // wrong key length; the seed stays valid
      {0, "27 02 KEY", "67 02"},
      {0, "27 01", "67 01 " + kZeros16},  // unlocked: zero seed
      {0, "27 02 KEY", "7F 27 24"},
      {0, "10 02", "50 02 00 32 01 F4"},  // a session change locks again
      {0, "2E FD 02 " + kBias, "7F 2E 33"},
      {0, "27 81", ""},  // suppressPosRsp honoured: a seed was issued but not shown,
      {0, "27 02 " + kZeros16, "7F 27 35"},  // so a key attempt counts as a failure
  });
}

// Two testers on one bus share the identifiers: a second requestSeed while a seed is pending
// must answer the same seed, or it voids the seed the first tester is answering and both keys
// then fail as wrong keys (a concurrent flash told its loser to check its key file). Each seed
// still admits one key: the repeated request does not buy a second attempt.
TEST(UdsGolden, SecurityAccessRepeatsAPendingSeed) {
  Harness h;
  h.run({{0, "10 03", kExt}, {0, "27 01", "67 01 SEED"}});
  const Bytes first = h.seed;
  h.run({{0, "27 01", "67 01 SEED"}});
  EXPECT_EQ(h.seed, first);
  h.run({{0, "27 02 KEY", "67 02"}, {0, "27 02 KEY", "7F 27 24"}});
  // After a wrong key the seed is used up: the next request gets a new one.
  h.run({{0, "10 02", "50 02 00 32 01 F4"}, {0, "27 01", "67 01 SEED"}});
  const Bytes second = h.seed;
  EXPECT_NE(second, first);
  h.run({{0, "27 02 BADKEY", "7F 27 35"}, {0, "27 01", "67 01 SEED"}});
  EXPECT_NE(h.seed, second);
}

TEST(UdsGolden, SecurityAccessLockout) {
  Harness h;
  h.run({
      {0, "10 03", kExt},
      {0, "27 01", "67 01 SEED"},
      {0, "27 02 BADKEY", "7F 27 35"},
      {0, "27 02 KEY", "7F 27 24"},  // the seed was used up by the failed attempt
      {0, "27 01", "67 01 SEED"},
      {0, "27 02 BADKEY", "7F 27 35"},
      {0, "27 01", "67 01 SEED"},
      {100, "27 02 BADKEY", "7F 27 36"},  // third failure: lock-out starts at 100 ms
      {100, "27 01", "7F 27 37"},
      {4000, "3E 80", ""},
      {8000, "3E 80", ""},
      {10099, "27 01", "7F 27 37"},
      {10099, "27 02 KEY", "7F 27 37"},
      {10100, "27 01", "67 01 SEED"},  // the delay has expired
      {10100, "27 02 KEY", "67 02"},
  });
  EXPECT_TRUE(sc_uds_unlocked(&h.srv));
}

TEST(UdsGolden, SecurityAccessEntropyFailure) {
  Harness h;
  h.dev.entropy_fail = true;
  h.run({{0, "10 03", kExt}, {0, "27 01", "7F 27 22"}, {0, "27 02 " + kZeros16, "7F 27 24"}});
}

TEST(UdsGolden, ReadDataByIdentifier) {
  Harness h;
  std::string many = "22";
  for (int i = 0; i < 17; ++i) many += " F1 95";
  h.run({
      {0, "22 F1 8C", "62 F1 8C " + kSerial},
      {0, "22 F1 8C F1 95", "62 F1 8C " + kSerial + " F1 95 " + kVersion},
      {0, "22 12 34 F1 95", "62 F1 95 " + kVersion},  // unknown DIDs in a list are skipped
      {0, "22 12 34", "7F 22 31"},
      {0, "22 12 34 56 78", "7F 22 31"},
      {0, "22", "7F 22 13"},
      {0, "22 F1", "7F 22 13"},
      {0, "22 F1 8C F1", "7F 22 13"},
      {0, many, "7F 22 13"},  // more than SC_UDS_MAX_READ_DIDS
      {0, "22 FD 03", "7F 22 33"},
      {0, "22 FD 04", "7F 22 22"},
      {0, "22 FD 10 FD 10", "7F 22 14"},
      {0, "22 FD 02", "62 FD 02 00 00 00 00 00 00 00 00 00 00 00 00"},
  });
  h.run(cat(unlocked(), {{0, "22 FD 03", "62 FD 03 5E C2"}}));
}

TEST(UdsGolden, WriteDataByIdentifier) {
  Harness h;
  h.run({
      {0, "2E FD 02 " + kBias, "7F 2E 33"},  // default session
      {0, "2E FD", "7F 2E 13"},
      {0, "2E FD 02", "7F 2E 13"},
      {0, "2E 12 34 00", "7F 2E 31"},  // unknown DID before the security check
      {0, "2E F1 8C 00", "7F 2E 31"},  // read-only
      {0, "10 03", kExt},
      {0, "2E FD 02 " + kBias, "7F 2E 33"},  // extended but locked
  });
  h.run(cat(unlocked(), {
                            {0, "2E FD 02 01 02", "7F 2E 13"},  // the field bias is 12 bytes
                            {0, "2E FD 02 " + kBias, "6E FD 02"},
                            {0, "22 FD 02", "62 FD 02 " + kBias},
                            {0, "2E FD 00 00 01 02", "7F 2E 31"},     // image does not decode
                            {0, "22 FD 00", "62 FD 00 53 01 02 03"},  // old image still there
                            {0, "2E FD 00 53 AA BB", "6E FD 00"},
                            {0, "22 FD 00", "62 FD 00 53 AA BB"},
                        }));
  h.dev.store_rc = SC_NRC_GENERAL_PROGRAMMING_FAILURE;
  h.run({{0, "2E FD 00 53 CC", "7F 2E 72"}, {0, "22 FD 00", "62 FD 00 53 AA BB"}});
}

// responsePending: 0x78 at once, repeated every 2 s, the final answer from poll; a request
// meanwhile gets 0x21; S3 does not run while pending.
TEST(UdsGolden, WriteResponsePending) {
  Harness h;
  h.dev.busy_ms = 6900;
  h.run(cat(unlocked(), {
                            {100, "2E FD 00 53 11 22", "7F 2E 78"},
                            {1500, "3E 00", "7F 3E 21"},
                            {2099, "POLL", ""},
                            {2100, "POLL", "7F 2E 78"},
                            {4100, "POLL", "7F 2E 78"},
                            {6100, "POLL", "7F 2E 78"},
                            {7000, "POLL", "6E FD 00"},
                            {7000, "22 FD 00", "62 FD 00 53 11 22"},
                            {7000, "27 01", "67 01 " + kZeros16},  // still extended and unlocked
                        }));
  h.dev.busy_ms = 300;
  h.dev.store_rc = SC_NRC_GENERAL_PROGRAMMING_FAILURE;
  h.run({{7000, "2E FD 00 53 33", "7F 2E 78"},
         {7300, "POLL", "7F 2E 72"},
         {7300, "22 FD 00", "62 FD 00 53 11 22"}});
}

TEST(UdsGolden, RoutineControl) {
  Harness h;
  h.run({
      {0, "31 01 02 01 00 0A", "7F 31 33"},
      {0, "31 01 02", "7F 31 13"},
      {0, "31", "7F 31 13"},
      {0, "31 00 02 01", "7F 31 12"},
      {0, "31 04 02 01", "7F 31 12"},
      {0, "31 01 12 34", "7F 31 31"},
      {0, "10 03", kExt},
      {0, "31 01 02 01 00 0A", "7F 31 33"},
  });
  h.run(
      cat(unlocked(), {
                          {0, "31 03 02 01", "7F 31 24"},  // results before start
                          {0, "31 02 02 01", "7F 31 24"},  // stop when not running
                          {0, "31 01 02 01", "7F 31 13"},  // missing option record
                          {0, "31 01 02 01 00 00", "7F 31 31"},
                          {0, "31 01 02 01 00 0A", "71 01 02 01 00"},
                          {0, "31 01 02 01 00 0A", "7F 31 24"},
                          {0, "31 03 02 01", "71 03 02 01 01 01 02 03 04 05 06 07 08 09 0A 0B 0C"},
                          {0, "31 83 02 01", ""},
                          {0, "31 02 02 01", "71 02 02 01"},
                          {0, "31 01 02 02 00 05", "71 01 02 02 00"},
                          {0, "31 82 02 02", ""},
                      }));
  h.dev.moving = true;  // the replayed sensor moves: refused
  h.run({{0, "31 01 02 02 00 05", "7F 31 22"}});
}

TEST(UdsGolden, RoutinePendingIgnoresSuppress) {
  Harness h;
  h.dev.busy_ms = 500;
  h.run(cat(unlocked(), {
                            {0, "31 81 02 01 00 0A", "7F 31 78"},
                            {499, "POLL", ""},
                            {500, "POLL", "71 01 02 01 00"},
                        }));
}

TEST(UdsGolden, S3TimeoutReturnsToDefault) {
  Harness h;
  h.run(cat(unlocked(), {
                            {4999, "3E 80", ""},  // keeps the session alive
                            {9998, "POLL", ""},
                            {9999, "POLL", ""},
                            {9999, "27 01", "7F 27 7F"},  // back in default, locked
                            {9999, "2E FD 02 " + kBias, "7F 2E 33"},
                        }));
  EXPECT_EQ(h.srv.stats.s3_timeouts, 1u);
  EXPECT_EQ(h.dev.sessions.back(), SC_UDS_SESSION_DEFAULT);
  EXPECT_FALSE(sc_uds_unlocked(&h.srv));
}

TEST(Uds, BusyTransportIsRetried) {
  Harness h;
  h.busy_sends = 2;
  const Bytes r = hex("22 F1 95");
  sc_uds_request(&h.srv, r.data(), r.size(), 0);
  EXPECT_TRUE(h.out.empty());
  sc_uds_poll(&h.srv, 1);
  EXPECT_TRUE(h.out.empty());
  sc_uds_poll(&h.srv, 2);
  ASSERT_EQ(h.out.size(), 1u);
  EXPECT_EQ(h.out[0], hex("62 F1 95 " + kVersion));
}

TEST(Uds, LargeResponse) {
  Harness h;
  const Bytes r = hex("22 FD 10");
  sc_uds_request(&h.srv, r.data(), r.size(), 0);
  ASSERT_EQ(h.out.size(), 1u);
  EXPECT_EQ(h.out[0].size(), 3u + 3000u);
}

// Seeds never repeat, even when the entropy source returns the same bytes every time.
TEST(SecurityAccess, SeedsNeverRepeat) {
  for (bool constant : {false, true}) {
    uint32_t now = 0;
    FakeDevice dev(&now);
    dev.entropy_constant = constant;
    std::set<Bytes> seen;
    for (int i = 0; i < 2000; ++i) {
      uint8_t seed[SC_UDS_SEED_LEN];
      ASSERT_EQ(sc_sa_new_seed(&dev.sa, now, seed), SC_NRC_POSITIVE_RESPONSE);
      Bytes s(seed, seed + SC_UDS_SEED_LEN);
      ASSERT_NE(s, Bytes(SC_UDS_SEED_LEN, 0));
      ASSERT_TRUE(seen.insert(s).second) << "repeated seed at " << i;
    }
  }
}

TEST(Uds, InitRejectsIncompleteTables) {
  uint32_t now = 0;
  FakeDevice dev(&now);
  sc_uds_server_t s;
  sc_uds_config_t c{&dev.ops, &dev.sa, &Harness::send, nullptr};
  dev.ops.poll_pending = nullptr;
  EXPECT_EQ(sc_uds_init(&s, &c, 0), SC_ERR_ARG);
  c.ops = nullptr;
  EXPECT_EQ(sc_uds_init(&s, &c, 0), SC_ERR_ARG);
}

}  // namespace

namespace {

TEST(Uds, NrcNamesAndBusy) {
  EXPECT_STREQ(sc_nrc_name(SC_NRC_SECURITY_ACCESS_DENIED), "securityAccessDenied");
  EXPECT_STREQ(sc_nrc_name(SC_NRC_POSITIVE_RESPONSE), "positiveResponse");
  EXPECT_STREQ(sc_nrc_name(static_cast<sc_nrc_t>(0x99)), "unknownNRC");
  Harness h;
  h.busy_sends = 1;
  const Bytes r = hex("3E 00");
  sc_uds_request(&h.srv, r.data(), r.size(), 0);
  EXPECT_TRUE(sc_uds_busy(&h.srv));
  sc_uds_poll(&h.srv, 1);
  EXPECT_FALSE(sc_uds_busy(&h.srv));
  EXPECT_EQ(h.out.at(0), hex("7E 00"));
}

}  // namespace
