// ISO-TP (ISO 15765-2) of firmware/core: loopback between two links at every message length
// 1..4095, golden frame bytes, block size / STmin both ways, lost / duplicated / reordered CFs,
// FC WAIT and OVFLW, the N_Bs and N_Cr timeouts, and a transmit mailbox that is sometimes full.
#include <gtest/gtest.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <random>
#include <vector>

extern "C" {
#include "sc/isotp.h"
}

namespace {

struct Frame {
  uint32_t id;
  std::vector<uint8_t> d;
  uint32_t t_ms;
};

struct Node {
  std::unique_ptr<sc_isotp_t> link{new sc_isotp_t};
  std::vector<std::vector<uint8_t>> rx;
  std::vector<sc_status_t> done;
  std::deque<Frame> *wire = nullptr;
  std::vector<Frame> *log = nullptr;
  uint32_t *now = nullptr;
  int busy_every = 0;  // >0: every n-th send_frame call answers SC_ERR_BUSY
  int calls = 0;

  static sc_status_t send(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc) {
    auto *n = static_cast<Node *>(ctx);
    if (n->busy_every > 0 && (++n->calls % n->busy_every) == 0) return SC_ERR_BUSY;
    Frame f{id, std::vector<uint8_t>(data, data + dlc), *n->now};
    if (n->log) n->log->push_back(f);
    if (n->wire) n->wire->push_back(f);
    return SC_OK;
  }
  static void on_rx(void *ctx, const uint8_t *msg, size_t len) {
    static_cast<Node *>(ctx)->rx.emplace_back(msg, msg + len);
  }
  static void on_done(void *ctx, sc_status_t st) { static_cast<Node *>(ctx)->done.push_back(st); }

  void init(uint32_t tx, uint32_t rx_id, uint8_t bs = 0, uint8_t st = 0, uint8_t pad = 1,
            uint16_t limit = 0, uint8_t wft = SC_ISOTP_DEFAULT_WFT_MAX) {
    sc_isotp_config_t c{};
    c.tx_id = tx;
    c.rx_id = rx_id;
    c.block_size = bs;
    c.st_min = st;
    c.wft_max = wft;
    c.padding = pad;
    c.rx_limit = limit;
    c.send_frame = &Node::send;
    c.on_rx = &Node::on_rx;
    c.on_tx_done = &Node::on_done;
    c.ctx = this;
    ASSERT_EQ(sc_isotp_init(link.get(), &c), SC_OK);
  }
};

// Two links on one simulated bus: A is the tester (0x7E0 -> 0x7E8), B the sensor.
struct Bus {
  uint32_t now = 0;
  std::deque<Frame> wire;
  std::vector<Frame> log;
  Node a, b;
  // Optional interference: return false to drop; may push extra frames to `wire`.
  std::function<bool(Frame &, size_t index)> filter;
  size_t delivered = 0;

  Bus(uint8_t bs = 0, uint8_t st = 0, uint8_t pad = 1, uint16_t limit = 0) {
    for (Node *n : {&a, &b}) {
      n->wire = &wire;
      n->log = &log;
      n->now = &now;
    }
    a.init(SC_CAN_ID_REQUEST, SC_CAN_ID_RESPONSE, bs, st, pad, limit);
    b.init(SC_CAN_ID_RESPONSE, SC_CAN_ID_REQUEST, bs, st, pad, limit);
  }
  void deliver_all() {
    while (!wire.empty()) {
      Frame f = wire.front();
      wire.pop_front();
      if (filter && !filter(f, delivered++)) continue;
      sc_isotp_on_frame(a.link.get(), f.id, f.d.data(), static_cast<uint8_t>(f.d.size()), now);
      sc_isotp_on_frame(b.link.get(), f.id, f.d.data(), static_cast<uint8_t>(f.d.size()), now);
    }
  }
  // Run 1 ms steps until `done` or `max_ms` elapsed.
  void run(const std::function<bool()> &done, uint32_t max_ms = 10000) {
    for (uint32_t i = 0; i < max_ms; ++i) {
      deliver_all();
      sc_isotp_poll(a.link.get(), now);
      sc_isotp_poll(b.link.get(), now);
      deliver_all();
      if (done()) break;
      ++now;
    }
  }
};

std::vector<uint8_t> pattern(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> v(n);
  for (auto &x : v) x = static_cast<uint8_t>(rng());
  return v;
}

std::vector<uint8_t> H(std::initializer_list<int> l) {
  std::vector<uint8_t> v;
  for (int x : l) v.push_back(static_cast<uint8_t>(x));
  return v;
}

void feed(Node &n, uint32_t id, const std::vector<uint8_t> &d, uint32_t now) {
  sc_isotp_on_frame(n.link.get(), id, d.data(), static_cast<uint8_t>(d.size()), now);
}

void send_all_lengths(uint8_t bs, uint8_t pad) {
  Bus bus(bs, 0, pad);
  for (size_t len = 1; len <= SC_ISOTP_MAX_MSG; ++len) {
    const auto msg = pattern(len, static_cast<uint32_t>(len));
    const size_t frames_before = bus.log.size();
    ASSERT_EQ(sc_isotp_send(bus.a.link.get(), msg.data(), msg.size(), bus.now), SC_OK);
    bus.run([&] { return !bus.a.done.empty(); });
    ASSERT_EQ(bus.a.done.size(), 1u) << len;
    ASSERT_EQ(bus.a.done[0], SC_OK) << len;
    ASSERT_EQ(bus.b.rx.size(), 1u) << len;
    ASSERT_EQ(bus.b.rx[0], msg) << len;
    // No frame more than the protocol minimum (FF + CFs + FCs for this block size).
    ASSERT_EQ(bus.log.size() - frames_before, sc_isotp_min_frames(len, bs)) << len;
    for (size_t i = frames_before; i < bus.log.size(); ++i) {
      ASSERT_TRUE(pad ? bus.log[i].d.size() == 8u : bus.log[i].d.size() <= 8u);
    }
    bus.a.done.clear();
    bus.b.rx.clear();
  }
  EXPECT_EQ(bus.b.link->stats.rx_wrong_sn, 0u);
}

TEST(IsoTp, EveryLengthPaddedNoBlockLimit) { send_all_lengths(0, 1); }
TEST(IsoTp, EveryLengthUnpaddedBlockSize5) { send_all_lengths(5, 0); }

TEST(IsoTp, ServerToClientDirection) {
  Bus bus(2, 0, 1);
  for (size_t len : {1u, 7u, 8u, 62u, 63u, 304u, 4095u}) {
    const auto msg = pattern(len, 99);
    ASSERT_EQ(sc_isotp_send(bus.b.link.get(), msg.data(), msg.size(), bus.now), SC_OK);
    bus.run([&] { return !bus.b.done.empty(); });
    ASSERT_EQ(bus.b.done.back(), SC_OK);
    ASSERT_EQ(bus.a.rx.back(), msg);
    bus.b.done.clear();
  }
}

// Golden frames: 20 bytes 00..13 from 0x7E0, receiver BS 0 STmin 0, padded with 0xCC.
TEST(IsoTp, GoldenFramesTwentyBytes) {
  Bus bus;
  std::vector<uint8_t> msg(20);
  for (size_t i = 0; i < msg.size(); ++i) msg[i] = static_cast<uint8_t>(i);
  ASSERT_EQ(sc_isotp_send(bus.a.link.get(), msg.data(), msg.size(), 0), SC_OK);
  bus.run([&] { return !bus.a.done.empty(); });
  ASSERT_EQ(bus.log.size(), 4u);
  EXPECT_EQ(bus.log[0].id, 0x7E0u);
  EXPECT_EQ(bus.log[0].d, H({0x10, 0x14, 0x00, 0x01, 0x02, 0x03, 0x04, 0x05}));
  EXPECT_EQ(bus.log[1].id, 0x7E8u);
  EXPECT_EQ(bus.log[1].d, H({0x30, 0x00, 0x00, 0xCC, 0xCC, 0xCC, 0xCC, 0xCC}));
  EXPECT_EQ(bus.log[2].d, H({0x21, 0x06, 0x07, 0x08, 0x09, 0x0A, 0x0B, 0x0C}));
  EXPECT_EQ(bus.log[3].d, H({0x22, 0x0D, 0x0E, 0x0F, 0x10, 0x11, 0x12, 0x13}));
}

TEST(IsoTp, GoldenSingleFrames) {
  Bus padded;
  const auto m = H({0x22, 0xF1, 0x8C});
  sc_isotp_send(padded.a.link.get(), m.data(), m.size(), 0);
  EXPECT_EQ(padded.log.at(0).d, H({0x03, 0x22, 0xF1, 0x8C, 0xCC, 0xCC, 0xCC, 0xCC}));
  Bus bare(0, 0, 0);
  sc_isotp_send(bare.a.link.get(), m.data(), m.size(), 0);
  EXPECT_EQ(bare.log.at(0).d, H({0x03, 0x22, 0xF1, 0x8C}));
  bare.run([&] { return !bare.b.rx.empty(); });
  EXPECT_EQ(bare.b.rx.at(0), m);
}

TEST(IsoTp, SequenceNumberWrapsAfter15) {
  Bus bus;
  const auto msg = pattern(6 + 7 * 20, 5);  // 20 CFs: SN 1..15, 0..4
  sc_isotp_send(bus.a.link.get(), msg.data(), msg.size(), 0);
  bus.run([&] { return !bus.a.done.empty(); });
  std::vector<int> sn;
  for (const auto &f : bus.log)
    if (f.id == 0x7E0u && (f.d[0] >> 4) == 2) sn.push_back(f.d[0] & 15);
  ASSERT_EQ(sn.size(), 20u);
  for (size_t i = 0; i < sn.size(); ++i) EXPECT_EQ(sn[i], static_cast<int>((i + 1) % 16));
  EXPECT_EQ(bus.b.rx.at(0), msg);
}

// The receiver advertises BS: one FC after the FF and one after every BS CFs.
TEST(IsoTp, ReceiverAdvertisesBlockSize) {
  Bus bus(3, 0);
  const auto msg = pattern(6 + 7 * 10, 6);  // 10 CFs -> FCs after FF, CF3, CF6, CF9
  sc_isotp_send(bus.a.link.get(), msg.data(), msg.size(), 0);
  bus.run([&] { return !bus.a.done.empty(); });
  size_t fcs = 0;
  for (const auto &f : bus.log)
    if (f.id == 0x7E8u) {
      EXPECT_EQ(f.d, H({0x30, 0x03, 0x00, 0xCC, 0xCC, 0xCC, 0xCC, 0xCC}));
      ++fcs;
    }
  EXPECT_EQ(fcs, 4u);
  EXPECT_EQ(bus.b.rx.at(0), msg);
}

// As sender, honour the peer's STmin: CFs at least STmin apart, not much more.
TEST(IsoTp, SenderHonoursStMinMilliseconds) {
  Bus bus(0, 5);
  const auto msg = pattern(6 + 7 * 8, 7);
  sc_isotp_send(bus.a.link.get(), msg.data(), msg.size(), 0);
  bus.run([&] { return !bus.a.done.empty(); });
  std::vector<uint32_t> t;
  for (const auto &f : bus.log)
    if (f.id == 0x7E0u && (f.d[0] >> 4) == 2) t.push_back(f.t_ms);
  ASSERT_EQ(t.size(), 8u);
  for (size_t i = 1; i < t.size(); ++i) {
    EXPECT_GE(t[i] - t[i - 1], 5u);
    EXPECT_LE(t[i] - t[i - 1], 7u);
  }
  EXPECT_EQ(bus.b.rx.at(0), msg);
}

TEST(IsoTp, SenderHonoursStMinMicrosecondsAndReserved) {
  for (uint8_t st : {uint8_t{0xF5}, uint8_t{0x90}}) {
    Bus bus(0, st);
    const auto msg = pattern(6 + 7 * 3, 8);
    sc_isotp_send(bus.a.link.get(), msg.data(), msg.size(), 0);
    bus.run([&] { return !bus.a.done.empty(); }, 100000);
    std::vector<uint32_t> t;
    for (const auto &f : bus.log)
      if (f.id == 0x7E0u && (f.d[0] >> 4) == 2) t.push_back(f.t_ms);
    ASSERT_EQ(t.size(), 3u);
    // 0xF5 = 500 us: more than 0 ms apart on a 1 ms clock; 0x90 reserved: treated as 127 ms.
    const uint32_t min_gap = st == 0xF5 ? 1u : 127u;
    for (size_t i = 1; i < t.size(); ++i) EXPECT_GE(t[i] - t[i - 1], min_gap);
    EXPECT_EQ(bus.b.rx.at(0), msg);
  }
}

// Interference on CFs from A: drop, duplicate, or swap. The receiver must discard the message
// (N_WRONG_SN) and be ready for the next one.
void interfere(const std::function<void(Bus &)> &arm, uint32_t expect_wrong_sn) {
  Bus bus;
  arm(bus);
  const auto msg = pattern(100, 9);
  sc_isotp_send(bus.a.link.get(), msg.data(), msg.size(), 0);
  bus.run([&] { return !bus.a.done.empty(); });
  bus.run([&] { return false; }, 20);
  EXPECT_TRUE(bus.b.rx.empty());
  EXPECT_EQ(bus.b.link->stats.rx_wrong_sn, expect_wrong_sn);
  EXPECT_FALSE(sc_isotp_rx_busy(bus.b.link.get()));
  bus.filter = nullptr;
  const auto next = pattern(50, 10);
  sc_isotp_send(bus.a.link.get(), next.data(), next.size(), bus.now);
  bus.run([&] { return !bus.b.rx.empty(); });
  ASSERT_EQ(bus.b.rx.size(), 1u);
  EXPECT_EQ(bus.b.rx[0], next);
}

bool is_cf(const Frame &f, int sn) { return f.id == 0x7E0u && f.d[0] == 0x20 + sn; }

TEST(IsoTp, LostConsecutiveFrame) {
  interfere([](Bus &b) { b.filter = [](Frame &f, size_t) { return !is_cf(f, 3); }; }, 1);
}
TEST(IsoTp, DuplicatedConsecutiveFrame) {
  interfere(
      [](Bus &b) {
        auto once = std::make_shared<bool>(false);
        b.filter = [once, &b](Frame &f, size_t) {
          if (is_cf(f, 2) && !*once) {
            *once = true;
            b.wire.push_front(f);  // the same CF again right after this one
          }
          return true;
        };
      },
      1);
}
TEST(IsoTp, OutOfOrderConsecutiveFrames) {
  interfere(
      [](Bus &b) {
        auto held = std::make_shared<std::vector<Frame>>();
        b.filter = [held, &b](Frame &f, size_t) {
          if (is_cf(f, 2) && held->empty()) {
            held->push_back(f);  // hold CF2, deliver it after CF3
            return false;
          }
          if (is_cf(f, 3) && !held->empty()) {
            b.wire.push_front(held->front());
            held->clear();
          }
          return true;
        };
      },
      1);
}

// A single link whose frames are captured, the peer's frames injected by the test.
struct Solo {
  uint32_t now = 0;
  std::vector<Frame> log;
  Node n;
  explicit Solo(uint8_t wft = SC_ISOTP_DEFAULT_WFT_MAX, uint16_t limit = 0, uint8_t bs = 0) {
    n.log = &log;
    n.now = &now;
    n.init(SC_CAN_ID_REQUEST, SC_CAN_ID_RESPONSE, bs, 0, 1, limit, wft);
  }
  void poll_to(uint32_t t) {
    while (now < t) {
      ++now;
      sc_isotp_poll(n.link.get(), now);
    }
  }
};

TEST(IsoTp, FlowControlWaitRestartsNBs) {
  Solo s;
  const auto msg = pattern(30, 11);
  ASSERT_EQ(sc_isotp_send(s.n.link.get(), msg.data(), msg.size(), 0), SC_OK);
  ASSERT_EQ(s.log.size(), 1u);  // the FF
  s.poll_to(900);
  feed(s.n, 0x7E8, H({0x31, 0, 0, 0xCC, 0xCC, 0xCC, 0xCC, 0xCC}), s.now);
  s.poll_to(1800);  // 1800 ms after the FF but only 900 after the WAIT
  feed(s.n, 0x7E8, H({0x31, 0, 0}), s.now);
  s.poll_to(2700);
  EXPECT_TRUE(s.n.done.empty());
  EXPECT_EQ(s.log.size(), 1u);  // nothing sent while waiting
  feed(s.n, 0x7E8, H({0x30, 0, 0, 0xCC, 0xCC, 0xCC, 0xCC, 0xCC}), s.now);
  s.poll_to(2710);
  ASSERT_EQ(s.n.done.size(), 1u);
  EXPECT_EQ(s.n.done[0], SC_OK);
  EXPECT_EQ(s.log.size(), 1u + 4u);  // FF + 4 CFs (30 = 6 + 7*3 + 3)
  EXPECT_EQ(s.n.link->stats.fc_wait_rx, 2u);
}

TEST(IsoTp, TooManyFlowControlWaitsAbort) {
  Solo s(2);
  const auto msg = pattern(30, 12);
  sc_isotp_send(s.n.link.get(), msg.data(), msg.size(), 0);
  for (int i = 0; i < 3; ++i) feed(s.n, 0x7E8, H({0x31, 0, 0}), s.now);
  ASSERT_EQ(s.n.done.size(), 1u);
  EXPECT_EQ(s.n.done[0], SC_ERR_STATE);
  EXPECT_FALSE(sc_isotp_tx_busy(s.n.link.get()));
}

TEST(IsoTp, FlowControlOverflowAbortsSender) {
  Solo s;
  const auto msg = pattern(300, 13);
  sc_isotp_send(s.n.link.get(), msg.data(), msg.size(), 0);
  feed(s.n, 0x7E8, H({0x32, 0, 0, 0xCC, 0xCC, 0xCC, 0xCC, 0xCC}), 1);
  ASSERT_EQ(s.n.done.size(), 1u);
  EXPECT_EQ(s.n.done[0], SC_ERR_BUF);
  EXPECT_EQ(s.log.size(), 1u);
  // An invalid flow status also aborts.
  sc_isotp_send(s.n.link.get(), msg.data(), msg.size(), 2);
  feed(s.n, 0x7E8, H({0x35, 0, 0}), 3);
  EXPECT_EQ(s.n.done.back(), SC_ERR_STATE);
}

TEST(IsoTp, ReceiverAnswersOverflowBeyondLimit) {
  Bus bus(0, 0, 1, 100);
  const auto big = pattern(101, 14);
  sc_isotp_send(bus.a.link.get(), big.data(), big.size(), 0);
  bus.run([&] { return !bus.a.done.empty(); });
  EXPECT_EQ(bus.a.done.at(0), SC_ERR_BUF);
  ASSERT_EQ(bus.log.size(), 2u);
  EXPECT_EQ(bus.log[1].d, H({0x32, 0x00, 0x00, 0xCC, 0xCC, 0xCC, 0xCC, 0xCC}));
  EXPECT_EQ(bus.b.link->stats.rx_overflows, 1u);
  EXPECT_TRUE(bus.b.rx.empty());
  const auto ok = pattern(100, 15);  // at the limit: accepted
  sc_isotp_send(bus.a.link.get(), ok.data(), ok.size(), bus.now);
  bus.run([&] { return !bus.b.rx.empty(); });
  EXPECT_EQ(bus.b.rx.at(0), ok);
}

TEST(IsoTp, EscapedFirstFrameIsOverflow) {
  Solo s;  // as receiver of 0x7E8 frames
  feed(s.n, 0x7E8, H({0x10, 0x00, 0x00, 0x00, 0x10, 0x00, 0xAA, 0xBB}), 0);  // 4096 bytes
  ASSERT_EQ(s.log.size(), 1u);
  EXPECT_EQ(s.log[0].d, H({0x32, 0x00, 0x00, 0xCC, 0xCC, 0xCC, 0xCC, 0xCC}));
  EXPECT_FALSE(sc_isotp_rx_busy(s.n.link.get()));
}

TEST(IsoTp, NBsTimeout) {
  Solo s;
  const auto msg = pattern(40, 16);
  sc_isotp_send(s.n.link.get(), msg.data(), msg.size(), 0);
  s.poll_to(999);
  EXPECT_TRUE(s.n.done.empty());
  s.poll_to(1000);
  ASSERT_EQ(s.n.done.size(), 1u);
  EXPECT_EQ(s.n.done[0], SC_ERR_TIMEOUT);
  EXPECT_EQ(s.n.link->stats.tx_timeouts, 1u);
  // A late FC is ignored.
  feed(s.n, 0x7E8, H({0x30, 0, 0}), 1001);
  EXPECT_EQ(s.log.size(), 1u);
}

TEST(IsoTp, NCrTimeout) {
  Solo s;
  feed(s.n, 0x7E8, H({0x10, 0x14, 1, 2, 3, 4, 5, 6}), 0);  // FF of 20 bytes
  EXPECT_TRUE(sc_isotp_rx_busy(s.n.link.get()));
  s.poll_to(10);
  feed(s.n, 0x7E8, H({0x21, 7, 8, 9, 10, 11, 12, 13}), s.now);
  s.poll_to(1009);
  EXPECT_TRUE(sc_isotp_rx_busy(s.n.link.get()));
  s.poll_to(1010);
  EXPECT_FALSE(sc_isotp_rx_busy(s.n.link.get()));
  EXPECT_EQ(s.n.link->stats.rx_timeouts, 1u);
  feed(s.n, 0x7E8, H({0x22, 14, 15, 16, 17, 18, 19, 20}), 1011);  // late CF: ignored
  EXPECT_TRUE(s.n.rx.empty());
}

TEST(IsoTp, NewFrameDuringReceptionReplacesIt) {
  Solo s;
  feed(s.n, 0x7E8, H({0x10, 0x14, 1, 2, 3, 4, 5, 6}), 0);
  feed(s.n, 0x7E8, H({0x02, 0x3E, 0x00, 0xCC, 0xCC, 0xCC, 0xCC, 0xCC}), 1);
  ASSERT_EQ(s.n.rx.size(), 1u);
  EXPECT_EQ(s.n.rx[0], H({0x3E, 0x00}));
  EXPECT_EQ(s.n.link->stats.rx_unexpected, 1u);
  EXPECT_FALSE(sc_isotp_rx_busy(s.n.link.get()));
}

TEST(IsoTp, MalformedFramesIgnored) {
  Solo s;
  feed(s.n, 0x7E8, H({0x00, 1, 2}), 0);                    // SF_DL 0
  feed(s.n, 0x7E8, H({0x05, 1, 2}), 0);                    // SF_DL beyond the DLC
  feed(s.n, 0x7E8, H({0x08, 1, 2, 3, 4, 5, 6, 7}), 0);     // SF_DL 8 on classic CAN
  feed(s.n, 0x7E8, H({0x10, 0x14, 1, 2, 3}), 0);           // FF shorter than 8 bytes
  feed(s.n, 0x7E8, H({0x10, 0x05, 1, 2, 3, 4, 5, 6}), 0);  // FF_DL that fits an SF
  feed(s.n, 0x7E8, H({0x21, 1, 2, 3, 4, 5, 6, 7}), 0);     // CF without FF
  feed(s.n, 0x7E8, H({0x45, 1}), 0);                       // PCI type 4
  feed(s.n, 0x123, H({0x02, 0x3E, 0x00}), 0);              // other id
  EXPECT_TRUE(s.n.rx.empty());
  EXPECT_TRUE(s.log.empty());
  EXPECT_FALSE(sc_isotp_rx_busy(s.n.link.get()));
}

TEST(IsoTp, FullMailboxIsRetried) {
  Bus bus(4, 0);
  bus.a.busy_every = 2;
  bus.b.busy_every = 3;
  for (size_t len : {5u, 64u, 333u, 4095u}) {
    const auto msg = pattern(len, static_cast<uint32_t>(len) + 17);
    ASSERT_EQ(sc_isotp_send(bus.a.link.get(), msg.data(), msg.size(), bus.now), SC_OK);
    bus.run([&] { return !bus.a.done.empty(); });
    ASSERT_EQ(bus.a.done.at(0), SC_OK);
    ASSERT_EQ(bus.b.rx.at(0), msg);
    bus.a.done.clear();
    bus.b.rx.clear();
  }
}

TEST(IsoTp, ArgumentsAndBusy) {
  Solo s;
  const auto msg = pattern(4096, 1);
  EXPECT_EQ(sc_isotp_send(s.n.link.get(), msg.data(), 0, 0), SC_ERR_ARG);
  EXPECT_EQ(sc_isotp_send(s.n.link.get(), msg.data(), 4096, 0), SC_ERR_ARG);
  EXPECT_EQ(sc_isotp_send(s.n.link.get(), msg.data(), 100, 0), SC_OK);
  EXPECT_EQ(sc_isotp_send(s.n.link.get(), msg.data(), 100, 0), SC_ERR_BUSY);
  sc_isotp_config_t c{};
  c.tx_id = 0x800;  // not 11-bit
  c.send_frame = &Node::send;
  sc_isotp_t l;
  EXPECT_EQ(sc_isotp_init(&l, &c), SC_ERR_ARG);
  c.tx_id = 0x7E0;
  c.send_frame = nullptr;
  EXPECT_EQ(sc_isotp_init(&l, &c), SC_ERR_ARG);
}

TEST(IsoTp, MinimumFrameCount) {
  EXPECT_EQ(sc_isotp_min_frames(1, 0), 1u);
  EXPECT_EQ(sc_isotp_min_frames(7, 0), 1u);
  EXPECT_EQ(sc_isotp_min_frames(8, 0), 3u);   // FF, FC, CF
  EXPECT_EQ(sc_isotp_min_frames(13, 0), 3u);  // 6 + 7
  EXPECT_EQ(sc_isotp_min_frames(14, 0), 4u);
  EXPECT_EQ(sc_isotp_min_frames(4095, 0), 1u + 585u + 1u);
  EXPECT_EQ(sc_isotp_min_frames(4095, 8), 1u + 585u + 74u);
}

}  // namespace
