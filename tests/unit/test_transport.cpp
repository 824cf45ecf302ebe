// Host transports (host/src/transport): port URIs, key files, the NRC advice lines, and the error
// paths of the kernel backends that can be exercised on any machine (no CAN, no I2C adapter, no
// GPIO chip here: each must fail with one clear line, not a crash or a silent success). The
// working paths run against the real kernel in the VM stage (tests/vm) and against the
// simulator in tests/proto.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <optional>

#include "sc/device.h"
#include "sc/uds.h"
#include "transport/gpio_reset.hpp"
#include "transport/link.hpp"
#include "transport/sensor_client.hpp"
#include "transport/stream.hpp"
#include "transport/uds_client.hpp"

namespace tr = sc::transport;

namespace {

std::string error_of(const std::function<void()> &f) {
  try {
    f();
  } catch (const sc::Error &e) {
    return e.what();
  }
  return "";
}

bool has(const std::string &s, const std::string &sub) { return s.find(sub) != std::string::npos; }

}  // namespace

TEST(PortUri, AcceptsTheDocumentedForms) {
  auto p = tr::parse_port_uri("can:can0");
  EXPECT_EQ(p.kind, tr::PortUri::Kind::Can);
  EXPECT_EQ(p.path, "can0");
  EXPECT_EQ(p.tx_id, 0x7E0u);
  EXPECT_EQ(p.rx_id, 0x7E8u);
  p = tr::parse_port_uri("can:vcan0,tx=0x701,rx=0x709");
  EXPECT_EQ(p.path, "vcan0");
  EXPECT_EQ(p.tx_id, 0x701u);
  EXPECT_EQ(p.rx_id, 0x709u);
  p = tr::parse_port_uri("sim:/tmp/x.sock");
  EXPECT_EQ(p.kind, tr::PortUri::Kind::Sim);
  EXPECT_EQ(p.path, "/tmp/x.sock");
  p = tr::parse_port_uri("i2c:/dev/i2c-1@0x68");
  EXPECT_EQ(p.kind, tr::PortUri::Kind::I2c);
  EXPECT_EQ(p.path, "/dev/i2c-1");
  EXPECT_EQ(p.i2c_addr, 0x68u);
  p = tr::parse_port_uri("sim-i2c:/tmp/x.sock");
  EXPECT_EQ(p.kind, tr::PortUri::Kind::SimI2c);
  EXPECT_EQ(p.i2c_addr, 0x68u);
  p = tr::parse_port_uri("sim-i2c:/tmp/x.sock@0x21");
  EXPECT_EQ(p.i2c_addr, 0x21u);
}

TEST(PortUri, RejectsBadOnesWithTheAcceptedForms) {
  for (const char *bad :
       {"can0", "usb:1", "can:", "can:can0,tx=0x800", "can:can0,foo=1", "can:can0,tx=0x7E8",
        "i2c:/dev/i2c-1", "i2c:/dev/i2c-1@0x78", "i2c:/dev/i2c-1@zz"}) {
    const std::string e = error_of([&] { tr::parse_port_uri(bad); });
    EXPECT_FALSE(e.empty()) << bad;
    EXPECT_TRUE(has(e, bad)) << e;
  }
}

TEST(KeyFile, ThirtyTwoHexCharacters) {
  const std::string path = "/tmp/sc_test_key_" + std::to_string(::getpid());
  std::ofstream(path) << "  00112233445566778899AABBCCDDEEff\n";
  const auto k = tr::load_key_file(path);
  ASSERT_EQ(k.size(), 16u);
  EXPECT_EQ(k[0], 0x00);
  EXPECT_EQ(k[10], 0xAA);
  EXPECT_EQ(k[15], 0xFF);
  std::ofstream(path) << "0011";
  EXPECT_TRUE(has(error_of([&] { tr::load_key_file(path); }), "32 hex characters"));
  std::ofstream(path) << "00112233445566778899aabbccddeegg";
  EXPECT_TRUE(has(error_of([&] { tr::load_key_file(path); }), "32 hex characters"));
  ::unlink(path.c_str());
}

// The host's HMAC key (OpenSSL) equals the firmware's (sc_sa_compute_key).
TEST(KeyFile, HostKeyEqualsFirmwareKey) {
  std::vector<std::uint8_t> secret(16), seed(16);
  for (int i = 0; i < 16; ++i) {
    secret[i] = static_cast<std::uint8_t>(i * 7 + 1);
    seed[i] = static_cast<std::uint8_t>(255 - i * 3);
  }
  std::uint8_t fw[SC_UDS_KEY_LEN];
  sc_sa_compute_key(secret.data(), seed.data(), fw);
  EXPECT_EQ(tr::compute_key(secret, seed), std::vector<std::uint8_t>(fw, fw + SC_UDS_KEY_LEN));
}

TEST(Explain, OneLineWithWhatToDo) {
  auto line = [](std::uint8_t sid, std::uint8_t nrc) {
    return tr::explain(tr::NrcError(sid, nrc, "x"), "write the parameter image");
  };
  EXPECT_EQ(line(0x27, 0x35), "security access denied: is this the device's key file?");
  EXPECT_TRUE(has(line(0x27, 0x36), "locked"));
  EXPECT_TRUE(has(line(0x27, 0x37), "wait"));
  EXPECT_TRUE(has(line(0x2E, 0x31), "invalid"));
  EXPECT_TRUE(has(line(0x2E, 0x31), "nothing was changed"));
  EXPECT_TRUE(has(line(0x2E, 0x72), "old parameters stay active"));
  EXPECT_TRUE(has(line(0x31, 0x22), "still"));
  EXPECT_TRUE(has(line(0x2E, 0x33), "--key-file"));
  for (std::uint8_t nrc : {0x10, 0x11, 0x12, 0x13, 0x14, 0x21, 0x22, 0x24, 0x31, 0x33, 0x35, 0x36,
                           0x37, 0x72, 0x7E, 0x7F}) {
    const std::string s = line(0x22, nrc);
    EXPECT_EQ(s.find('\n'), std::string::npos);
    EXPECT_FALSE(s.empty());
  }
}

// No SocketCAN in this kernel (or no such interface in the VM): a clear line either way.
TEST(KernelBackends, CanErrorsSayWhatToCheck) {
  const std::string e = error_of([] { tr::open_kernel_isotp("nosuchcan0", 0x7E0, 0x7E8); });
  ASSERT_FALSE(e.empty());
  const int fd = ::socket(PF_CAN, SOCK_DGRAM, 6 /* CAN_ISOTP */);
  if (fd < 0 && errno == EAFNOSUPPORT) {
    EXPECT_TRUE(has(e, "no SocketCAN")) << e;
  } else {
    if (fd >= 0) ::close(fd);
    EXPECT_TRUE(has(e, "no CAN interface nosuchcan0") || has(e, "can-isotp")) << e;
  }
  EXPECT_FALSE(error_of([] { tr::open_can_frame_source("nosuchcan0", 0x180, 4); }).empty());
}

TEST(KernelBackends, I2cDevErrorsSayWhatToCheck) {
  const std::string e = error_of([] { tr::open_i2c_dev("/dev/i2c-nosuch", 0x68); });
  EXPECT_TRUE(has(e, "no I2C bus /dev/i2c-nosuch")) << e;
  // A file that is not an i2c-dev node.
  const std::string e2 = error_of([] { tr::open_i2c_dev("/dev/null", 0x68); });
  EXPECT_TRUE(has(e2, "not an i2c-dev node")) << e2;
}

TEST(KernelBackends, GpioErrorsSayWhatToCheck) {
  const auto spec = tr::parse_gpio_spec("gpiochip-nosuch:17");
  EXPECT_EQ(spec.chip, "gpiochip-nosuch");
  EXPECT_EQ(spec.line, 17u);
  const std::string e = error_of([&] { tr::pulse_reset(spec, 1, 0); });
  EXPECT_TRUE(has(e, "no GPIO chip gpiochip-nosuch")) << e;
  for (const char *bad : {"gpiochip0", ":3", "gpiochip0:", "gpiochip0:x"})
    EXPECT_FALSE(error_of([&] { tr::parse_gpio_spec(bad); }).empty()) << bad;
}

TEST(SimBackend, NoSimulatorSaysHowToStartIt) {
  const std::string e = error_of([] { tr::open_sim_isotp("/tmp/sc-nosuch.sock", 0x7E0, 0x7E8); });
  EXPECT_TRUE(has(e, "is strapcal-device running")) << e;
  const std::string e2 = error_of([] { tr::open_sim_i2c("/tmp/sc-nosuch.sock", 0x68); });
  EXPECT_TRUE(has(e2, "is strapcal-device running")) << e2;
}

// The stream decoder rebuilds a set from its 4 frames and drops an incomplete one.
TEST(Stream, DecodesTheDocumentedLayout) {
  const std::int32_t v[6] = {1, -2, 2048, 0x7FFFFFFF, -0x7FFFFFFF - 1, 9};
  std::uint8_t fr[SC_STREAM_FRAMES][8];
  sc_stream_set_t w{};
  for (int i = 0; i < 6; ++i) w.v[i] = v[i];
  w.temp_degc = -5 * 65536;
  w.seq = 0xFFFE;
  w.flags = 0x81;
  w.kind = SC_STREAM_KIND_COMP;
  sc_stream_set_encode(&w, fr);
  tr::StreamDecoder dec(0x180);
  std::optional<tr::StreamSet> got;
  for (unsigned k = 0; k < 4; ++k) {
    tr::CanFrame f;
    f.id = 0x180 + k;
    f.dlc = 8;
    std::memcpy(f.data, fr[k], 8);
    got = dec.feed(f);
    if (k < 3) {
      EXPECT_FALSE(got);
    }
  }
  ASSERT_TRUE(got);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(got->v[i], v[i]);
  EXPECT_EQ(got->temp_q16, -5 * 65536);
  EXPECT_EQ(got->seq, 0xFFFE);
  EXPECT_EQ(got->flags, 0x81);
  EXPECT_EQ(got->kind, SC_STREAM_KIND_COMP);
  // Frame base+1 lost: the set is dropped and counted.
  for (unsigned k : {0u, 2u, 3u}) {
    tr::CanFrame f;
    f.id = 0x180 + k;
    f.dlc = 8;
    std::memcpy(f.data, fr[k], 8);
    EXPECT_FALSE(dec.feed(f));
  }
  EXPECT_EQ(dec.dropped(), 1u);
}
