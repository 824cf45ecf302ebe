// End to end over the simulator bus: strapcal (the CLI and the host library) against
// strapcal-device (the firmware core as a Linux program), each test on its own device with its
// own flash file. Parameter sets come from the simulator's truth (`strapcal simulate
// --save-truth`), i.e. a realistic fitted set; sessions from `strapcal simulate` or written here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <future>
#include <thread>

#include "io/error.hpp"
#include "io/session_csv.hpp"
#include "sc/comp.h"
#include "sc/crc32c.h"
#include "sc/device.h"
#include "sc/image.h"
#include "sc/le.h"
#include "sim_device.hpp"
#include "transport/link.hpp"
#include "transport/sensor_client.hpp"
#include "transport/uds_client.hpp"

namespace {

using sc::test::run;
using sc::test::SimDevice;
namespace tr = sc::transport;

const std::string kCli = SC_STRAPCAL_EXE;
const std::string kDev = SC_DEVICE_EXE;

// Data shared by all tests of this process: a truth parameter set, its image, a static session
// and a session with motion (the simulator's default plan), made once.
struct Data {
  std::string dir, truth, image, static_csv, motion_csv, moving_csv;
  std::vector<unsigned char> image_bytes;
  ~Data() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
};

const Data &data() {
  static Data d = [] {
    Data x;
    x.dir = sc::test::make_temp_dir("proto_data");
    x.truth = x.dir + "/truth.json";
    x.image = x.dir + "/truth.bin";
    x.static_csv = x.dir + "/static.csv";
    x.motion_csv = x.dir + "/motion.csv";
    x.moving_csv = x.dir + "/moving.csv";
    std::string out;
    if (run(kCli + " simulate -q --plan static --duration 20 --rate 200 --lat 45 --seed 7 " +
                "--save-truth " + x.truth + " -o " + x.static_csv,
            &out) != 0)
      throw std::runtime_error("simulate failed: " + out);
    if (run(kCli + " simulate -q --plan default --rate 200 --lat 45 --seed 7 --truth " + x.truth +
                " -o " + x.motion_csv,
            &out) != 0)
      throw std::runtime_error("simulate failed: " + out);
    if (run(kCli + " image encode " + x.truth + " -o " + x.image, &out) != 0)
      throw std::runtime_error("image encode failed: " + out);
    x.image_bytes = sc::test::read_bytes(x.image);
    // A sensor turning steadily about its z axis at 30 deg/s (1 g on z): never still.
    std::string csv = "t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb,temp_degc\n";
    for (int i = 0; i < 2000; ++i)
      csv += std::to_string(i * 0.005) + ",3,-2,2048,1,0," + std::to_string(490 + i % 3) + ",25\n";
    sc::test::write_text(x.moving_csv, csv);
    return x;
  }();
  return d;
}

class ProtoE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    (void)data();
    dir_ = sc::test::make_temp_dir("proto");
    dev_ = std::make_unique<SimDevice>(kDev, dir_);
  }
  void TearDown() override {
    if (dev_) {
      EXPECT_EQ(dev_->stop(), 0) << "strapcal-device did not shut down cleanly";
    }
    // Keep the directory (flash file, device log) of a failed test for inspection.
    std::error_code ec;
    if (!HasFailure()) std::filesystem::remove_all(dir_, ec);
  }
  int cli(const std::string &args, std::string *out = nullptr) {
    std::string o;
    const int rc = run(kCli + " " + args, &o);
    if (out) *out = o;
    return rc;
  }
  std::string flash_args(const std::string &input, const std::string &key = "") {
    return "flash " + input + " --port " + dev_->port() + " --key-file " +
           (key.empty() ? dev_->key() : key);
  }
  std::vector<unsigned char> read_image() {
    const std::string path = dir_ + "/readback.bin";
    ::unlink(path.c_str());
    std::string out;
    EXPECT_EQ(cli("read --port " + dev_->port() + " --image-out " + path, &out), 0) << out;
    return sc::test::read_bytes(path);
  }
  std::vector<std::uint8_t> secret() { return tr::load_key_file(dev_->key()); }
  std::string dir_;
  std::unique_ptr<SimDevice> dev_;
};

// The flashed image reads back byte-identical, through CAN (sim:) and through I2C (sim-i2c:).
TEST_F(ProtoE2E, FlashFittedImageReadsBackByteIdentical) {
  dev_->start();
  std::string out;
  ASSERT_EQ(cli(flash_args(data().truth), &out), 0) << out;
  EXPECT_NE(out.find("read-back matched"), std::string::npos) << out;
  EXPECT_EQ(read_image(), data().image_bytes);
  // JSON out: decodes to the same fixed-point set.
  ASSERT_EQ(cli("read --port " + dev_->port() + " --out " + dir_ + "/back.json", &out), 0) << out;
  ASSERT_EQ(cli("image encode " + dir_ + "/back.json -o " + dir_ + "/back.bin", &out), 0) << out;
  EXPECT_EQ(sc::test::read_bytes(dir_ + "/back.bin"), data().image_bytes);
  // Over the I2C register map: same image again (the store writes the other slot).
  ASSERT_EQ(cli("flash " + data().image + " --port sim-i2c:" + dev_->socket() + " --key-file " +
                    dev_->key(),
                &out),
            0)
      << out;
  const std::string i2c_back = dir_ + "/i2c_back.bin";
  ASSERT_EQ(cli("read --port sim-i2c:" + dev_->socket() + " --image-out " + i2c_back, &out), 0)
      << out;
  EXPECT_EQ(sc::test::read_bytes(i2c_back), data().image_bytes);
}

// ECUReset re-mounts the store: same image; a power cycle (new process, same flash file) too.
TEST_F(ProtoE2E, ResetAndPowerCycleKeepTheImage) {
  dev_->start();
  std::string out;
  ASSERT_EQ(cli(flash_args(data().image), &out), 0) << out;
  {
    auto link = tr::open_message_link(tr::parse_port_uri(dev_->port()));
    tr::UdsClient uds(*link);
    uds.ecu_reset(SC_UDS_RESET_HARD);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto img = uds.read_did(SC_DID_PARAM_IMAGE);
    EXPECT_EQ(std::vector<unsigned char>(img.begin(), img.end()), data().image_bytes);
    const auto st = tr::parse_status(uds.read_did(SC_DID_STATUS));
    EXPECT_EQ(st.resets, 2u);  // the flash's commit reset and ours
    EXPECT_EQ(st.session, SC_UDS_SESSION_DEFAULT);
    EXPECT_TRUE(st.flags & SC_DEVICE_ST_IMAGE_VALID);
  }
  ASSERT_EQ(dev_->stop(), 0);
  dev_->start();
  EXPECT_EQ(read_image(), data().image_bytes);
}

// Wrong key: one clear line; the third failure locks; the right key is refused during the
// lock-out; nothing was written.
TEST_F(ProtoE2E, WrongKeyAndLockOut) {
  dev_->start();
  const std::string bad = dir_ + "/wrong.hex";
  sc::test::write_text(bad, "ffeeddccbbaa99887766554433221100\n");
  std::string out;
  const int refused = sc::exit_status(sc::ErrorCode::DeviceRefused);
  EXPECT_EQ(cli(flash_args(data().image, bad), &out), refused) << out;
  // The advice is the point here: the message names the key file.
  EXPECT_NE(out.find("security access denied: is this the device's key file?"), std::string::npos)
      << out;
  EXPECT_EQ(cli(flash_args(data().image, bad), &out), refused) << out;
  EXPECT_EQ(cli(flash_args(data().image, bad), &out), refused) << out;
  EXPECT_NE(out.find("locked"), std::string::npos) << out;
  EXPECT_EQ(cli(flash_args(data().image), &out), refused) << out;  // right key, but locked out
  EXPECT_NE(out.find("wait"), std::string::npos) << out;
  ASSERT_EQ(cli("read --port " + dev_->port(), &out), 0) << out;
  EXPECT_NE(out.find("none stored"), std::string::npos) << out;
  // The lock-out shows in the status.
  auto link = tr::open_message_link(tr::parse_port_uri(dev_->port()));
  tr::UdsClient uds(*link);
  const auto st = tr::parse_status(uds.read_did(SC_DID_STATUS));
  EXPECT_TRUE(st.flags & SC_DEVICE_ST_LOCKOUT);
}

// S3: without requests the device falls back to the default session and locks.
TEST_F(ProtoE2E, SessionExpiresAfterS3) {
  dev_->start();
  auto link = tr::open_message_link(tr::parse_port_uri(dev_->port()));
  tr::UdsClient uds(*link);
  uds.session(SC_UDS_SESSION_EXTENDED);
  ASSERT_TRUE(uds.unlock(secret()));
  uds.write_did(SC_DID_STREAM, {SC_STREAM_BOTH});  // allowed while unlocked
  EXPECT_EQ(tr::parse_status(uds.read_did(SC_DID_STATUS)).session, SC_UDS_SESSION_EXTENDED);
  std::this_thread::sleep_for(std::chrono::milliseconds(SC_UDS_S3_MS + 700));
  const auto st = tr::parse_status(uds.read_did(SC_DID_STATUS));
  EXPECT_EQ(st.session, SC_UDS_SESSION_DEFAULT);
  EXPECT_FALSE(st.flags & SC_DEVICE_ST_UNLOCKED);
  try {
    uds.write_did(SC_DID_STREAM, {SC_STREAM_BOTH});
    FAIL() << "write accepted after the session expired";
  } catch (const tr::NrcError &e) {
    EXPECT_EQ(e.nrc(), SC_NRC_SECURITY_ACCESS_DENIED);
  }
}

// An invalid image is refused with 0x31 and the old parameters stay active (flash and RAM).
TEST_F(ProtoE2E, InvalidImageRefusedOldParametersStay) {
  dev_->start();
  std::string out;
  ASSERT_EQ(cli(flash_args(data().image), &out), 0) << out;
  auto link = tr::open_message_link(tr::parse_port_uri(dev_->port()));
  tr::UdsClient uds(*link);
  const auto before = tr::parse_status(uds.read_did(SC_DID_STATUS));
  uds.session(SC_UDS_SESSION_EXTENDED);
  uds.session(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_TRUE(uds.unlock(secret()));
  std::vector<std::uint8_t> good(data().image_bytes.begin(), data().image_bytes.end());
  std::vector<std::vector<std::uint8_t>> bad;
  bad.push_back(good);
  bad.back()[100] ^= 0x01;                                                     // CRC mismatch
  bad.push_back(std::vector<std::uint8_t>(good.begin(), good.begin() + 100));  // truncated
  {
    // Valid CRC, invalid field: T_min >= T_max.
    sc_cal_t cal;
    ASSERT_EQ(sc_image_decode(good.data(), good.size(), &cal), SC_OK);
    std::vector<std::uint8_t> img = good;
    sc_le_put32(img.data() + 32, sc_i32_to_u32(cal.t_max_degc));
    sc_le_put32(img.data() + 300, sc_crc32c(img.data(), 300));
    bad.push_back(img);
  }
  bad.push_back({0x53});  // one byte
  for (const auto &img : bad) {
    try {
      uds.write_did(SC_DID_PARAM_IMAGE, img);
      ADD_FAILURE() << "invalid image of " << img.size() << " bytes accepted";
    } catch (const tr::NrcError &e) {
      EXPECT_EQ(e.nrc(), SC_NRC_REQUEST_OUT_OF_RANGE);
    }
  }
  const auto back = uds.read_did(SC_DID_PARAM_IMAGE);
  EXPECT_EQ(back, good);
  const auto after = tr::parse_status(uds.read_did(SC_DID_STATUS));
  EXPECT_EQ(after.image_seq, before.image_seq);
  EXPECT_EQ(after.cal_id, before.cal_id);
  EXPECT_EQ(after.active_slot, before.active_slot);
  // The CLI refuses a damaged file before it touches the device.
  std::vector<unsigned char> dmg = data().image_bytes;
  dmg[200] ^= 0x80;
  sc::test::write_text(dir_ + "/damaged.bin", std::string(dmg.begin(), dmg.end()));
  EXPECT_EQ(cli(flash_args(dir_ + "/damaged.bin"), &out), sc::exit_status(sc::ErrorCode::BadInput))
      << out;
}

// A routine started while the replayed sensor turns is refused with a clear line.
TEST_F(ProtoE2E, RoutineRefusedWhileSensorMoves) {
  dev_->start({"--session", data().moving_csv});
  std::string out;
  ASSERT_EQ(cli(flash_args(data().image, "") + " --any-serial", &out), 0) << out;
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_NE(
      cli("zero --port " + dev_->port() + " --key-file " + dev_->key() + " --lat 45 --duration 5",
          &out),
      0);
  EXPECT_NE(out.find("keep the sensor still"), std::string::npos) << out;
  EXPECT_NE(cli("reversal --yes --port sim-i2c:" + dev_->socket() + " --key-file " + dev_->key() +
                    " --lat 45 --duration 5",
                &out),
            0);
  EXPECT_NE(out.find("keep the sensor still"), std::string::npos) << out;
  auto link = tr::open_message_link(tr::parse_port_uri(dev_->port()));
  tr::UdsClient uds(*link);
  const auto st = tr::parse_status(uds.read_did(SC_DID_STATUS));
  EXPECT_TRUE(st.flags & SC_DEVICE_ST_MOVING);
  EXPECT_FALSE(st.flags & SC_DEVICE_ST_FIELD_STORED);
}

// Zero-rate on the replayed static session (4x real time): accepted, stored, applied.
TEST_F(ProtoE2E, ZeroRateOnStillSensorIsStored) {
  dev_->start({"--session", data().static_csv, "--speed", "4"});
  std::string out;
  ASSERT_EQ(cli(flash_args(data().image), &out), 0) << out;
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ASSERT_EQ(
      cli("zero --port " + dev_->port() + " --key-file " + dev_->key() + " --lat 45 --duration 8",
          &out),
      0)
      << out;
  EXPECT_NE(out.find("field bias stored"), std::string::npos) << out;
  auto link = tr::open_message_link(tr::parse_port_uri(dev_->port()));
  tr::UdsClient uds(*link);
  const auto st = tr::parse_status(uds.read_did(SC_DID_STATUS));
  EXPECT_TRUE(st.flags & SC_DEVICE_ST_FIELD_STORED);
  EXPECT_EQ(st.field_source, 1u);  // SC_FIELD_SRC_ZERO_RATE
  const auto fb = uds.read_did(SC_DID_FIELD_BIAS);
  ASSERT_EQ(fb.size(), 12u);
  // It still contains the horizontal Earth rate (10.6 deg/h at 45 deg): not all zero, and
  // within a MEMS gyro's plausible residual (0.2 deg/s).
  int nonzero = 0;
  for (int i = 0; i < 3; ++i) {
    const double b = std::ldexp(sc_u32_to_i32(sc_le_get32(fb.data() + 4 * i)), -22);
    nonzero += b != 0.0;
    EXPECT_LT(std::fabs(b), 0.2 * M_PI / 180.0);
  }
  EXPECT_GT(nonzero, 0);
}

// The compensated stream equals the host's run of the firmware's own code (sc_comp_apply) on
// the raw samples of the same sequence numbers, bit for bit.
TEST_F(ProtoE2E, CompensatedStreamEqualsHostEmulation) {
  dev_->start({"--session", data().motion_csv, "--speed", "2"});
  std::string out;
  ASSERT_EQ(cli(flash_args(data().image), &out), 0) << out;
  const std::string comp = dir_ + "/comp.csv", raw = dir_ + "/raw.csv";
  ASSERT_EQ(cli("record --port " + dev_->port() + " --duration 2 --compensated --out " + comp +
                    " --also-raw " + raw,
                &out),
            0)
      << out;
  const sc::Session c = sc::read_session_csv(comp);
  const sc::Session r = sc::read_session_csv(raw);
  ASSERT_EQ(c.samples.size(), r.samples.size());
  ASSERT_GT(c.samples.size(), 400u);  // 2 s at 2 x 200 Hz, minus start-up
  ASSERT_EQ(c.acc_unit, sc::AccUnit::Mps2);
  ASSERT_EQ(r.acc_unit, sc::AccUnit::Lsb);
  sc_cal_t cal;
  ASSERT_EQ(sc_image_decode(data().image_bytes.data(), data().image_bytes.size(), &cal), SC_OK);
  sc_comp_t emu;
  ASSERT_EQ(sc_comp_init(&emu, &cal, nullptr), SC_OK);
  std::size_t mismatches = 0, moving = 0;
  for (std::size_t i = 0; i < c.samples.size(); ++i) {
    const auto &rs = r.samples[i];
    const auto &cs = c.samples[i];
    ASSERT_EQ(rs.t_s, cs.t_s);
    sc_raw_sample_t in;
    for (int k = 0; k < 3; ++k) {
      in.acc_lsb[k] = static_cast<std::int32_t>(rs.acc[k]);
      in.gyr_lsb[k] = static_cast<std::int32_t>(rs.gyr[k]);
    }
    in.temp_degc = static_cast<sc_q16_16_t>(std::lround(rs.temp_degc * 65536.0));
    ASSERT_EQ(in.temp_degc * (1.0 / 65536.0), rs.temp_degc);  // exact in the CSV
    sc_comp_sample_t o;
    sc_comp_apply(&emu, &in, &o);
    for (int k = 0; k < 3; ++k) {
      mismatches += std::ldexp(cs.acc[k], 20) != o.acc_mps2[k];
      mismatches += std::ldexp(cs.gyr[k], 22) != o.gyr_rad_s[k];
    }
    moving += std::fabs(cs.gyr[2]) > 0.1;
  }
  EXPECT_EQ(mismatches, 0u);
  (void)moving;
}

// The raw stream carries exactly the replayed session's counts and temperature, in order.
TEST_F(ProtoE2E, RawStreamIsTheReplayedSession) {
  dev_->start({"--session", data().motion_csv, "--speed", "2", "--stream", "raw"});
  const std::string raw = dir_ + "/raw_only.csv";
  std::string out;
  ASSERT_EQ(cli("record --port " + dev_->port() + " --duration 1 --raw --out " + raw, &out), 0)
      << out;
  // --compensated needs a compensated stream: a clear refusal in raw mode.
  EXPECT_EQ(cli("record --port " + dev_->port() + " --duration 1 --out " + dir_ + "/c.csv", &out),
            sc::exit_status(sc::ErrorCode::DeviceRefused))
      << out;
  EXPECT_NE(out.find("raw samples only"), std::string::npos) << out;
  const sc::Session rec = sc::read_session_csv(raw);
  const sc::Session src = sc::read_session_csv(data().motion_csv);
  ASSERT_GT(rec.samples.size(), 200u);
  auto same = [](const sc::Sample &a, const sc::Sample &b) {
    for (int k = 0; k < 3; ++k)
      if (a.acc[k] != std::lround(b.acc[k]) || a.gyr[k] != std::lround(b.gyr[k])) return false;
    return std::lround(b.temp_degc * 65536.0) == std::lround(a.temp_degc * 65536.0);
  };
  // Find the first recorded sample in the session, then every next one must follow it.
  std::size_t at = 0;
  while (at < src.samples.size() && !same(rec.samples[0], src.samples[at])) ++at;
  ASSERT_LT(at, src.samples.size()) << "first recorded sample not in the session";
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < rec.samples.size(); ++i)
    mismatches += !same(rec.samples[i], src.samples[(at + i) % src.samples.size()]);
  EXPECT_EQ(mismatches, 0u);
}

// FD03 reports the session's rate (the samples' own clock) also when the
// simulator replays it faster; the recording keeps the session's time stamps.
TEST_F(ProtoE2E, SpeedKeepsTheSessionRateInStreamConfig) {
  dev_->start({"--session", data().motion_csv, "--speed", "5", "--stream", "raw"});
  auto link = tr::open_message_link(tr::parse_port_uri(dev_->port()));
  tr::UdsClient uds(*link);
  const auto sm = uds.read_did(SC_DID_STREAM);
  sc_stream_config_t c;
  ASSERT_EQ(sc_stream_config_decode(sm.data(), sm.size(), &c), SC_OK);
  EXPECT_EQ(c.rate_hz, 200u);  // the session's rate, not 5 x 200
  const std::string raw = dir_ + "/fast.csv";
  std::string out;
  ASSERT_EQ(cli("record --port " + dev_->port() + " --duration 1 --raw --out " + raw, &out), 0)
      << out;
  const sc::Session rec = sc::read_session_csv(raw);
  ASSERT_GT(rec.samples.size(), 400u);  // ~1000 samples in 1 s of wall time at 5x
  EXPECT_NEAR(rec.samples[1].t_s - rec.samples[0].t_s, 0.005, 1e-9);
}

// A flash from another client resets the device while `record` runs.
// Before the fix record printed "64700 samples missed", exited 0 and wrote a 647 s jump.
TEST_F(ProtoE2E, RecordEndsCleanlyWhenTheStreamRestarts) {
  dev_->start({"--session", data().motion_csv, "--stream", "raw"});
  const std::string csv = dir_ + "/rec.csv";
  auto rec = std::async(std::launch::async, [&] {
    std::string o;
    const int rc =
        run(kCli + " record --port " + dev_->port() + " --duration 8 --raw --out " + csv, &o);
    return std::make_pair(rc, o);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  std::string out;
  ASSERT_EQ(cli(flash_args(data().image), &out), 0) << out;  // commits with an ECUReset
  const auto r = rec.get();
  EXPECT_EQ(r.first, sc::exit_status(sc::ErrorCode::Transport)) << r.second;
  EXPECT_NE(r.second.find("stream restarted"), std::string::npos) << r.second;
  EXPECT_EQ(r.second.find("samples missed"), std::string::npos) << r.second;
  const sc::Session s = sc::read_session_csv(csv);
  ASSERT_GT(s.samples.size(), 100u);
  // No jump: consecutive time stamps one sample apart.
  for (std::size_t i = 1; i < s.samples.size(); ++i)
    ASSERT_NEAR(s.samples[i].t_s - s.samples[i - 1].t_s, 0.005, 1e-6) << "at " << i;
}

// The persistent failed-attempt counter end to end: a wrong key, then the device restarts (power
// cycle of the simulator): the right key is refused during the power-up delay, with a clear
// message.
TEST_F(ProtoE2E, PowerCycleDoesNotResetTheFailedAttempts) {
  dev_->start();
  const std::string bad = dir_ + "/wrong.hex";
  sc::test::write_text(bad, "ffeeddccbbaa99887766554433221100\n");
  std::string out;
  EXPECT_NE(cli(flash_args(data().image, bad), &out), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(dev_->stop(), 0);
  dev_->start();
  EXPECT_NE(cli(flash_args(data().image), &out), 0);
  EXPECT_NE(out.find("power-up delay"), std::string::npos) << out;
  auto link = tr::open_message_link(tr::parse_port_uri(dev_->port()));
  tr::UdsClient uds(*link);
  const auto st = tr::parse_status(uds.read_did(SC_DID_STATUS));
  EXPECT_TRUE(st.flags2 & SC_DEVICE_ST2_SA_DELAY);
  EXPECT_GE(st.sa_failed, 1u);
}

// Two clients flashing one device at once. The device serves one session and cannot tell
// the testers apart (on the shared simulator bus they use the same identifiers), so the loser
// must be told that another client holds the session, never be asked about its key file.
// Before the fix, the second requestSeed replaced the first tester's pending seed, both took
// the first seed response for their own, both keys failed (0x35) with no sign of the other
// client, and the loser was asked about its key file in about 1 run in 6. Now a pending seed is
// answered again, a response counts only when it echoes our request, and the unlock path maps
// the NRCs a concurrent client causes (0x24, 0x21, 0x35 after foreign answers) to that message;
// answers queued before a request are dropped (another tester's seed response once passed for
// ours).
TEST_F(ProtoE2E, ConcurrentFlashLoserIsToldAnotherClientHoldsTheSession) {
  dev_->start();
  int losers = 0;
  // One round per device: a lost race can still cost the loser a wrong-key attempt (when the
  // other client's session change made a new seed), and repeated rounds would end in the
  // lock-out. --gtest_repeat runs more rounds, each on a fresh device.
  auto flash = [&] {
    std::string o;
    return std::make_pair(run(kCli + " " + flash_args(data().image), &o), o);
  };
  auto a = std::async(std::launch::async, flash);
  auto b = std::async(std::launch::async, flash);
  for (const auto &r : {a.get(), b.get()}) {
    if (r.first == 0) continue;
    ++losers;
    EXPECT_EQ(r.first, sc::exit_status(sc::ErrorCode::DeviceRefused)) << r.second;
    // The message is the point: it names the other client, not the key file.
    EXPECT_EQ(r.second.find("key file"), std::string::npos) << r.second;
    EXPECT_NE(r.second.find("another client"), std::string::npos) << r.second;
  }
  // Usually one wins (or both: once unlocked, the session is shared); both can lose, when
  // each one's session change locked the other: then each is told the same, and a retry works.
  std::printf("concurrent flashes: %d loser(s)\n", losers);
}

}  // namespace
