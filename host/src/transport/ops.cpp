// strapcal host — sensor operations (transport/ops.hpp).
#include "transport/ops.hpp"
#include "transport/ops_dronecan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include "io/files.hpp"
#include "io/params_json.hpp"
#include "sc/isotp.h"
#include "sc/le.h"
#include "sc/wire.h"
#include "transport/stream.hpp"

namespace sc::transport {

namespace {

// Whether a set has any quadratic g-sensitivity (G2) term (image version 2).
bool has_g2(const sc_cal_t &cal) {
  for (const auto &row : cal.g_sens2_rad_s_per_mps2sq)
    for (std::int32_t v : row)
      if (v != 0) return true;
  return false;
}

std::string image_error(const std::string &path, sc_status_t st) {
  return path + ": not a valid parameter image (" + sc_status_str(st) + ")";
}

std::string serial_of(const std::vector<std::uint8_t> &b) {
  std::string s;
  for (auto c : b) {
    if (c == 0) break;
    s += static_cast<char>(c);
  }
  return s;
}

// Counts the messages a link carries, for the ISO-TP minimum of the bench.
class CountingLink final : public MessageLink {
 public:
  explicit CountingLink(std::unique_ptr<MessageLink> inner) : inner_(std::move(inner)) {}
  void send(const std::vector<std::uint8_t> &m) override {
    inner_->send(m);
    min_ += sc_isotp_min_frames(m.size(), 0);
  }
  bool recv(std::vector<std::uint8_t> &m, int timeout_ms) override {
    const bool ok = inner_->recv(m, timeout_ms);
    if (ok) min_ += sc_isotp_min_frames(m.size(), 0);
    return ok;
  }
  std::string peer() const override { return inner_->peer(); }
  FrameStats stats() const override { return inner_->stats(); }
  std::uint64_t min_frames() const { return min_; }

 private:
  std::unique_ptr<MessageLink> inner_;
  std::uint64_t min_ = 0;
};

// Runs f; an NRC becomes the one-line advice of explain().
template <class F>
auto guarded(const std::string &what, F &&f) -> decltype(f()) {
  try {
    return f();
  } catch (const NrcError &e) {
    throw sc::Error(sc::ErrorCode::DeviceRefused, explain(e, what));
  }
}

// The device has one diagnostic session, whichever tester talks to it, and testers on one
// bus share the identifiers. When two clients unlock at once, this one can find the seed it
// answers used up by the other's key (requestSequenceError, a moment after it was issued), its
// key checked against a seed the other's session change made anew (invalidKey, after answers
// to requests this client did not send), or the device busy with the other's write. Those are
// reported as another client holding the session, not as a wrong key file; a wrong key with no
// sign of another client stays a key-file question.
const char *const kOtherClient =
    "cannot unlock the device: another client holds its diagnostic session (it unlocked, "
    "changed the session or is writing while this one was unlocking); wait until it has "
    "finished and retry";

bool another_client_unlocked(SensorClient &s) {
  for (int k = 0; k < 5; ++k) {
    try {
      const auto st = parse_status(s.read_did(SC_DID_STATUS));
      if ((st.flags & (SC_DEVICE_ST_UNLOCKED | SC_DEVICE_ST_WRITING)) != 0) return true;
    } catch (const TransportError &) {
      return false;  // no status: fall back to the NRC's own advice
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
  }
  return false;
}

void require_unlock(SensorClient &s, const std::vector<std::uint8_t> &secret, bool programming) {
  try {
    s.unlock(secret, programming);
  } catch (const NrcError &e) {
    switch (e.nrc()) {
      case SC_NRC_REQUEST_SEQUENCE_ERROR:  // our seed was taken by another key
      case SC_NRC_BUSY_REPEAT_REQUEST:     // another request is pending on the device
      case SC_NRC_CONDITIONS_NOT_CORRECT:
        if (e.sid() == SC_UDS_SID_SECURITY_ACCESS && e.nrc() == SC_NRC_CONDITIONS_NOT_CORRECT &&
            !e.other_client())
          break;  // no entropy on the device: its own advice
        throw sc::Error(sc::ErrorCode::DeviceRefused, kOtherClient);
      case SC_NRC_INVALID_KEY:
      case SC_NRC_EXCEEDED_ATTEMPTS:
        if (e.other_client() || another_client_unlocked(s))
          throw sc::Error(sc::ErrorCode::DeviceRefused,
                          std::string(kOtherClient) +
                              " (this attempt counted as a wrong key towards the lock-out)");
        break;
      case SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED: break;  // the lock-out's own advice
      default:
        if (e.other_client()) throw sc::Error(sc::ErrorCode::DeviceRefused, kOtherClient);
        break;
    }
    throw sc::Error(sc::ErrorCode::DeviceRefused, explain(e, "unlock the device"));
  }
}

}  // namespace

std::vector<std::uint8_t> load_image_or_params(const std::string &path) {
  auto bytes = sc::read_file_bytes(path);
  if (bytes.size() >= 4 && sc_le_get32(bytes.data()) == SC_IMAGE_MAGIC) {
    sc_cal_t cal;
    const sc_status_t st = sc_image_decode(bytes.data(), bytes.size(), &cal);
    if (st != SC_OK) throw sc::Error(image_error(path, st));
    return bytes;
  }
  const ParamsFile f = load_params_file(path);
  sc_cal_t cal;
  sc::check(sc_cal_from_params(&f.params, &cal), path + ": cannot quantise to the image formats");
  std::vector<std::uint8_t> img(SC_IMAGE_SIZE);
  std::size_t len = 0;
  sc::check(sc_image_encode(&cal, img.data(), img.size(), &len), path + ": image encode",
            sc::ErrorCode::Internal);
  img.resize(len);
  return img;
}

FlashResult flash_image(const PortUri &port, const std::vector<std::uint8_t> &image,
                        const FlashOptions &opt) {
  sc_cal_t cal;
  const sc_status_t st = sc_image_decode(image.data(), image.size(), &cal);
  if (st != SC_OK)
    throw sc::Error("refusing to flash an invalid image: " + std::string(sc_status_str(st)));
  // The reset line is checked before the device is touched, so a wrong --reset-gpio changes
  // nothing.
  if (opt.reset && opt.reset_gpio) check_reset_line(*opt.reset_gpio);
  const auto t0 = std::chrono::steady_clock::now();
  auto stage = [&](const std::string &s, std::size_t d, std::size_t t) {
    if (opt.progress) opt.progress(s, d, t);
  };
  FlashResult res;
  CountingLink *counter = nullptr;
  std::unique_ptr<SensorClient> dev;
  if (port.is_can_like()) {
    auto link = std::make_unique<CountingLink>(open_message_link(port));
    counter = link.get();
    dev = open_sensor_over(std::move(link));
  } else {
    dev = open_sensor(port);
  }
  // Serial check before anything is changed: flashing another unit's calibration is the one
  // mistake that passes every other check.
  const std::string dev_serial =
      serial_of(guarded("read the serial", [&] { return dev->read_did(SC_DID_SERIAL_NUMBER); }));
  const std::string img_serial(cal.serial, strnlen(cal.serial, SC_SERIAL_LEN));
  if (!opt.any_serial && !dev_serial.empty() && dev_serial != img_serial)
    throw sc::Error("the image is for serial \"" + img_serial + "\" but the device is \"" +
                    dev_serial + "\": nothing was changed (--force to override)");
  stage("unlock", 0, 1);
  require_unlock(*dev, opt.secret, true);
  stage("write", 0, image.size());
  try {
    dev->write_did(SC_DID_PARAM_IMAGE, image,
                   [&](std::size_t d, std::size_t t) { stage("write", d, t); });
  } catch (const NrcError &e) {
    // Unlocked a moment ago (far less than the 5 s session timeout): a lock or a session
    // refusal now means another client changed the session (which locks SecurityAccess) or
    // reset the device, i.e. another tester took the device over.
    if (e.nrc() == SC_NRC_SECURITY_ACCESS_DENIED ||
        e.nrc() == SC_NRC_SERVICE_NOT_SUPPORTED_IN_SESSION ||
        e.nrc() == SC_NRC_SUBFUNCTION_NOT_SUPPORTED_IN_SESSION)
      throw sc::Error(
          sc::ErrorCode::DeviceRefused,
          "cannot write the parameter image: another client took over the device's "
          "diagnostic session after this one unlocked it; nothing was written by this client: "
          "wait until the other client has finished and retry");
    std::string why = explain(e, "write the parameter image");
    // Firmware from before G2 was always applied (issue 30; its default build had no
    // SC_COMP_GSENS2) refuses an image with G2 terms with the same 0x31 as an invalid one.
    if (e.nrc() == SC_NRC_REQUEST_OUT_OF_RANGE && has_g2(cal))
      why +=
          " (the image has non-zero quadratic g-sensitivity (G2) terms, which an older "
          "firmware built without SC_COMP_GSENS2 refuses: update the firmware, or fit with "
          "G2 held at 0)";
    throw sc::Error(sc::ErrorCode::DeviceRefused, why);
  }
  stage("verify", 0, 1);
  auto back = guarded("read the image back", [&] { return dev->read_did(SC_DID_PARAM_IMAGE); });
  if (back != image) {
    std::size_t at = 0;
    while (at < back.size() && at < image.size() && back[at] == image[at]) ++at;
    throw sc::Error(sc::ErrorCode::DeviceRefused,
                    "read-back differs from the image written (first at byte " +
                        std::to_string(at) +
                        "): the device did not store it correctly; flash again");
  }
  if (opt.reset) {
    stage("commit", 0, 1);
    if (opt.reset_gpio) {
      pulse_reset(*opt.reset_gpio);
    } else {
      guarded("reset the device", [&] { dev->reset(); });
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    // After the reset the device mounted its store again: the image must have survived.
    back = guarded("read the image after the reset",
                   [&] { return dev->read_did(SC_DID_PARAM_IMAGE); });
    if (back != image)
      throw sc::Error(sc::ErrorCode::DeviceRefused,
                      "after the reset the device holds a different image: its flash did not "
                      "keep the new parameters; flash again and check the unit");
  }
  const auto s =
      parse_status(guarded("read the status", [&] { return dev->read_did(SC_DID_STATUS); }));
  if (!(s.flags & SC_DEVICE_ST_IMAGE_VALID) || s.cal_id != cal.cal_id)
    throw sc::Error(sc::ErrorCode::DeviceRefused,
                    "the device does not report the new calibration as active; flash again");
  res.image_seq = s.image_seq;
  res.verified = true;
  res.frames = dev->stats();
  if (counter) res.frames_min = counter->min_frames();
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stage("done", 1, 1);
  return res;
}

DeviceInfo read_device(const PortUri &port) {
  auto dev = open_sensor(port);
  DeviceInfo info;
  return guarded("read the device", [&] {
    info.serial = serial_of(dev->read_did(SC_DID_SERIAL_NUMBER));
    const auto v = dev->read_did(SC_DID_FW_VERSION);
    info.fw_version.assign(v.begin(), v.end());
    while (!info.fw_version.empty() && info.fw_version.back() == '\0') info.fw_version.pop_back();
    info.status = parse_status(dev->read_did(SC_DID_STATUS));
    const auto fb = dev->read_did(SC_DID_FIELD_BIAS);
    if (sc_field_bias_record_decode(fb.data(), fb.size(), info.field_bias_q22) != SC_OK)
      throw sc::Error(sc::ErrorCode::Transport,
                      "unexpected field-bias record length " + std::to_string(fb.size()));
    const auto sm = dev->read_did(SC_DID_STREAM);
    sc_stream_config_t sc;
    if (sc_stream_config_decode(sm.data(), sm.size(), &sc) == SC_OK) {
      info.stream_mode = sc.mode;
      info.stream_rate_hz = sc.rate_hz;
      info.stream_base_id = sc.base_id;
    }
    if (info.status.flags & SC_DEVICE_ST_IMAGE_VALID)
      info.image = dev->read_did(SC_DID_PARAM_IMAGE);
    return info;
  });
}

namespace {

// Calls tick(k) at k = 1, 2, ... seconds from a second thread while alive (around a request the
// device answers only when its window ends), then tick(-1) once if it ticked.
class Ticker {
 public:
  explicit Ticker(std::function<void(double)> tick) : tick_(std::move(tick)) {
    if (!tick_) return;
    th_ = std::thread([this] {
      const auto t0 = std::chrono::steady_clock::now();
      std::unique_lock<std::mutex> lk(m_);
      for (int k = 1;; ++k) {
        if (cv_.wait_until(lk, t0 + std::chrono::seconds(k), [this] { return stop_; })) break;
        tick_(k);
        ticked_ = true;
      }
      if (ticked_) tick_(-1);
    });
  }
  ~Ticker() {
    if (!th_.joinable()) return;
    {
      std::lock_guard<std::mutex> lk(m_);
      stop_ = true;
    }
    cv_.notify_all();
    th_.join();
  }
  Ticker(const Ticker &) = delete;
  Ticker &operator=(const Ticker &) = delete;

 private:
  std::function<void(double)> tick_;
  std::thread th_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false, ticked_ = false;
};

// Before a routine: the device must have a calibration in use and see the sensor still. Its
// motion detector restarts at "moving" on every power-up, reset or flash (a quarter second of
// still samples clears it, firmware/core/src/device.c): wait for that, bounded.
void wait_until_settled(SensorClient &dev, const RoutineOptions &opt) {
  const auto t0 = std::chrono::steady_clock::now();
  bool said = false;
  for (;;) {
    const auto st =
        parse_status(guarded("read the status", [&] { return dev.read_did(SC_DID_STATUS); }));
    if (!(st.flags & SC_DEVICE_ST_IMAGE_VALID))
      throw sc::Error(sc::ErrorCode::DeviceRefused,
                      "the device has no calibration in use (flash one first: strapcal flash); "
                      "the field bias corrects a calibrated sensor; nothing was changed");
    if (!(st.flags & SC_DEVICE_ST_MOVING)) {
      if (said && opt.info) opt.info("the device sees the sensor still");
      return;
    }
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (waited >= opt.settle_wait_s) {
      char b[200];
      std::snprintf(b, sizeof b,
                    "the device still reports motion after %.0f s: keep the sensor still on a "
                    "steady base and retry; nothing was changed",
                    opt.settle_wait_s);
      throw sc::Error(sc::ErrorCode::DeviceRefused, b);
    }
    if (!said && opt.info) {
      char b[200];
      std::snprintf(b, sizeof b,
                    "waiting (up to %.0f s) for the device to see the sensor still: its motion "
                    "detector restarts after a power-up, a reset or a flash",
                    opt.settle_wait_s);
      opt.info(b);
    }
    said = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

// The refusal of an aborted or rejected routine; for a reversal, what the rotation lacked.
std::string routine_failure(const RoutineRecord &r, bool reversal) {
  const auto st = static_cast<sc_field_state_t>(r.state);
  const auto why = static_cast<sc_field_reason_t>(r.reason);
  std::string s = std::string("the routine was ") +
                  (st == SC_FIELD_ABORTED ? "aborted" : "rejected") + ": " +
                  sc_field_reason_str(why);
  const int step = r.positions == 4 ? 90 : 180;
  const std::string pose =
      "pose " + std::to_string(r.pose + 1) + " of " + std::to_string(r.positions);
  if (reversal && why == SC_FIELD_R_TIMEOUT)
    s += " (" + pose + " never came: the sensor was not turned by " + std::to_string(step) +
         " deg about the vertical and set down still in time: the rotation is missing)";
  else if (reversal && why == SC_FIELD_R_ROT_ANGLE)
    s += " (the turn before " + pose + " was not " + std::to_string(step) +
         " deg, or not in the same direction as the one before)";
  else if (reversal && why == SC_FIELD_R_ROT_TILT)
    s += " (the turn before " + pose + " tilted the sensor: turn it about the vertical only)";
  else if (reversal)
    s += " (in " + pose + ")";
  return s + "; nothing was stored: keep the sensor still on a steady base and retry";
}

}  // namespace

RoutineRecord run_field_routine(const PortUri &port, bool reversal, const RoutineOptions &opt) {
  if (!(std::fabs(opt.lat_deg) <= 90.0)) throw sc::Error("--lat must be within -90..90 degrees");
  if (!(opt.duration_s >= 1 && opt.duration_s <= 3600))
    throw sc::Error("--duration must be within 1..3600 s");
  if (reversal && opt.positions != 2 && opt.positions != 4)
    throw sc::Error("--positions must be 2 or 4");
  auto dev = open_sensor(port);
  require_unlock(*dev, opt.secret, false);
  const std::uint16_t rid = reversal ? SC_RID_REVERSAL : SC_RID_ZERO_RATE;
  sc_routine_opt_t ro;
  ro.lat_udeg = static_cast<std::int32_t>(std::lround(opt.lat_deg * 1e6));
  ro.duration_s = static_cast<std::uint16_t>(std::lround(opt.duration_s));
  ro.positions = static_cast<std::uint8_t>(reversal ? opt.positions : 1);
  std::vector<std::uint8_t> option(SC_ROUTINE_REV_OPT_LEN);
  std::size_t option_len = 0;
  sc::check(sc_routine_opt_encode(&ro, reversal, option.data(), option.size(), &option_len),
            "routine option record", sc::ErrorCode::Internal);
  option.resize(option_len);
  auto say = [&](const std::string &s) {
    if (opt.info) opt.info(s);
  };
  wait_until_settled(*dev, opt);
  RoutineRecord r = parse_routine_record(guarded(
      "start the routine", [&] { return dev->routine(SC_UDS_ROUTINE_START, rid, option); }));
  say(std::string(reversal ? "reversal" : "zero-rate") + " started: keep the sensor still");
  int prompted_pose = 0;
  for (;;) {
    // Results answer (after responsePending) when the current window ends.
    {
      const int pose = r.pose + 1, total = std::max<int>(1, r.positions);
      Ticker tick(opt.progress ? std::function<void(double)>([&opt, pose, total](double t) {
        opt.progress(pose, total, t);
      })
                               : std::function<void(double)>());
      r = parse_routine_record(guarded("read the routine results",
                                       [&] { return dev->routine(SC_UDS_ROUTINE_RESULTS, rid); }));
    }
    const auto st = static_cast<sc_field_state_t>(r.state);
    if (st == SC_FIELD_DONE && r.committed) return r;
    if (st == SC_FIELD_ABORTED || st == SC_FIELD_REJECTED)
      throw sc::Error(sc::ErrorCode::DeviceRefused, routine_failure(r, reversal));
    if (st == SC_FIELD_ROTATE) {
      if (prompted_pose != r.pose + 1) {
        prompted_pose = r.pose + 1;
        if (opt.prompt) opt.prompt(prompted_pose, r.positions);
        say("waiting for the sensor to come to rest in position " + std::to_string(prompted_pose) +
            " of " + std::to_string(r.positions));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    if (st == SC_FIELD_IDLE)
      throw sc::Error(sc::ErrorCode::DeviceRefused,
                      "the routine is not running on the device (was it reset?)");
  }
}

Recording record_stream(const PortUri &port, const RecordOptions &opt) {
  if (port.kind == PortUri::Kind::DroneCan) {  // RawIMU of the node (transport/ops_dronecan)
    auto c = open_dronecan(port);
    return dronecan_record(*c, c->select_node(port.dcan_node), opt, port.text);
  }
  if (!port.is_can_like())
    throw sc::Error("the sample stream is sent on CAN: record from a can: or sim: port");
  if (!(opt.duration_s > 0 && opt.duration_s <= 24 * 3600))
    throw sc::Error("--duration must be positive (at most 24 h)");
  // The stream configuration (mode, rate, identifiers) from the device.
  std::vector<std::uint8_t> sm;
  {
    auto dev = open_sensor(port);
    sm = guarded("read the stream configuration", [&] { return dev->read_did(SC_DID_STREAM); });
  }
  sc_stream_config_t cfg;
  if (sc_stream_config_decode(sm.data(), sm.size(), &cfg) != SC_OK)
    throw sc::Error(sc::ErrorCode::Transport, "unexpected stream configuration record (" +
                                                  std::to_string(sm.size()) + " bytes)");
  const std::uint8_t mode = cfg.mode;
  Recording rec;
  rec.rate_hz = cfg.rate_hz;
  const std::uint16_t base = cfg.base_id;
  const bool need_raw = !opt.compensated || !opt.also_raw_path.empty();
  const bool need_comp = opt.compensated;
  if ((need_raw && mode != SC_STREAM_RAW && mode != SC_STREAM_BOTH) ||
      (need_comp && mode != SC_STREAM_COMP && mode != SC_STREAM_BOTH))
    throw sc::Error(sc::ErrorCode::DeviceRefused,
                    std::string("the device streams ") +
                        (mode == SC_STREAM_OFF   ? "nothing"
                         : mode == SC_STREAM_RAW ? "raw samples only"
                                                 : "compensated samples only") +
                        ": switch its stream (DID FD03, or strapcal-device --stream both)");
  if (rec.rate_hz == 0)
    throw sc::Error(sc::ErrorCode::DeviceRefused, "the device reports a sample rate of 0");
  auto src = open_frame_source(port, base, SC_STREAM_FRAMES);
  StreamDecoder dec(base);
  StreamRestartDetector restart;
  rec.main.acc_unit = opt.compensated ? AccUnit::Mps2 : AccUnit::Lsb;
  rec.main.gyr_unit = opt.compensated ? GyrUnit::RadS : GyrUnit::Lsb;
  rec.raw.acc_unit = AccUnit::Lsb;
  rec.raw.gyr_unit = GyrUnit::Lsb;
  rec.main.source = rec.raw.source = port.text;
  const double dt = 1.0 / rec.rate_hz;
  std::map<std::int64_t, StreamSet> raw_by_seq;
  std::int64_t seq0 = -1, last_seq = -1, unwrapped = 0;
  std::uint16_t prev = 0;
  const std::int64_t t_begin = now_ms();
  const std::int64_t deadline = t_begin + static_cast<std::int64_t>(opt.duration_s * 1000);
  std::int64_t last_frame = now_ms();
  while (now_ms() < deadline) {
    CanFrame f;
    if (!src->recv(f, 100)) {
      if (now_ms() - last_frame > 2000)
        throw sc::Error(sc::ErrorCode::Transport, "no sample frames on " + src->where() +
                                                      ": is the sensor powered and streaming?");
      continue;
    }
    last_frame = now_ms();
    const auto set = dec.feed(f);
    if (!set) continue;
    // A new stream (the device restarted: its sequence began again at 0) is not a wrap: the
    // recording ends with the last sample of the old stream.
    if (restart.restarted(*set)) {
      rec.restarted = true;
      rec.restarted_after_s = static_cast<double>(now_ms() - t_begin) / 1000.0;
      break;
    }
    // Unwrap the 16-bit sequence.
    if (seq0 < 0) {
      unwrapped = set->seq;
    } else {
      unwrapped += static_cast<std::uint16_t>(set->seq - prev);
    }
    prev = set->seq;
    if (seq0 < 0) seq0 = unwrapped;
    if (set->kind == SC_STREAM_KIND_RAW) {
      if (need_raw) raw_by_seq[unwrapped] = *set;
      if (!opt.compensated) {
        if (unwrapped <= last_seq) continue;
        last_seq = unwrapped;
      } else {
        continue;
      }
    } else if (set->kind == SC_STREAM_KIND_COMP) {
      if (!opt.compensated || unwrapped <= last_seq) continue;
      if (set->flags & SC_STREAM_FLAG_UNCALIBRATED)
        throw sc::Error(sc::ErrorCode::DeviceRefused,
                        "the device has no calibration: its compensated samples are not "
                        "meaningful; flash parameters first or record --raw");
      last_seq = unwrapped;
    } else {
      continue;
    }
    const StreamSet &s = *set;
    Sample smp;
    smp.t_s = static_cast<double>(unwrapped - seq0) * dt;
    smp.temp_degc = s.temp_q16 / 65536.0;
    for (int i = 0; i < 3; ++i) {
      if (opt.compensated) {
        smp.acc[i] = std::ldexp(static_cast<double>(s.v[i]), -20);
        smp.gyr[i] = std::ldexp(static_cast<double>(s.v[3 + i]), -22);
      } else {
        smp.acc[i] = s.v[i];
        smp.gyr[i] = s.v[3 + i];
      }
    }
    if (opt.compensated && !opt.also_raw_path.empty()) {
      const auto it = raw_by_seq.find(unwrapped);
      if (it == raw_by_seq.end()) continue;  // only samples with both sets
      Sample r;
      r.t_s = smp.t_s;
      r.temp_degc = it->second.temp_q16 / 65536.0;
      for (int i = 0; i < 3; ++i) {
        r.acc[i] = it->second.v[i];
        r.gyr[i] = it->second.v[3 + i];
      }
      rec.raw.samples.push_back(r);
      raw_by_seq.erase(raw_by_seq.begin(), std::next(it));
    }
    rec.main.samples.push_back(smp);
    if (opt.on_sample && !opt.on_sample(rec.main.samples.back())) break;
  }
  rec.dropped = dec.dropped();
  if (!rec.main.samples.empty()) {
    const double span = rec.main.samples.back().t_s - rec.main.samples.front().t_s;
    const auto expected = static_cast<std::uint64_t>(std::llround(span * rec.rate_hz)) + 1;
    rec.missed = expected - std::min<std::uint64_t>(expected, rec.main.samples.size());
  }
  if (rec.main.samples.empty())
    throw sc::Error(sc::ErrorCode::Transport, "no samples recorded from " + src->where());
  return rec;
}

}  // namespace sc::transport
