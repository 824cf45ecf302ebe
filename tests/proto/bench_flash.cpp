// Flash benchmark over the simulator bus: one full flash + verify of a typical image (the
// simulator's truth: session, unlock, write, read back, reset, read again, status) with the
// host library's flash_image, as `strapcal flash` runs it.
//   BENCH flash_frames <N>       CAN frames on the request/response identifiers, counted on the
//                                bus by a third node (a listening sim-bus client); the host's
//                                own ISO-TP count is checked against it
//   BENCH flash_frames_min <N>   the ISO-TP minimum (sc_isotp_min_frames) for the same UDS
//                                messages: SF, or FF + CFs + one FC
//   BENCH flash_frames_ratio <x> target <= 1.2
//   BENCH flash_seconds_sim <x>  wall time of the whole flash over the simulator bus
// Repeated 5 times; the median time is printed (the frame counts are identical every run).
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "sim_device.hpp"
#include "transport/ops.hpp"
#include "transport/simbus_client.hpp"
#include "transport/uds_client.hpp"

int main() {
  using namespace sc::test;
  namespace tr = sc::transport;
  try {
    const std::string dir = make_temp_dir("bench_flash");
    const std::string cli = SC_STRAPCAL_EXE;
    std::string out;
    if (run(cli + " simulate -q --plan static --duration 2 --seed 3 --save-truth " + dir +
                "/truth.json -o " + dir + "/s.csv",
            &out) != 0 ||
        run(cli + " image encode " + dir + "/truth.json -o " + dir + "/truth.bin", &out) != 0) {
      std::fprintf(stderr, "bench_flash: cannot make the image: %s\n", out.c_str());
      return 1;
    }
    const auto image = tr::load_image_or_params(dir + "/truth.bin");
    SimDevice dev(SC_DEVICE_EXE, dir);
    dev.start();
    tr::FlashOptions fo;
    fo.secret = tr::load_key_file(dev.key());
    std::vector<double> secs;
    tr::FlashResult r;
    std::uint64_t sniffed = 0;
    for (int i = 0; i < 5; ++i) {
      // The sniffer: another node on the bus, listening to 0x7E0..0x7E8.
      tr::SimBusClient sniffer(dev.socket());
      sniffer.listen(SC_CAN_ID_REQUEST, SC_CAN_ID_RESPONSE - SC_CAN_ID_REQUEST + 1);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      std::atomic<bool> stop{false};
      std::uint64_t count = 0;
      std::thread t([&] {
        tr::CanFrame f;
        for (;;) {
          if (sniffer.recv_can(f, 50)) {
            if (f.id == SC_CAN_ID_REQUEST || f.id == SC_CAN_ID_RESPONSE) ++count;
          } else if (stop) {
            break;
          }
        }
      });
      r = tr::flash_image(tr::parse_port_uri(dev.port()), image, fo);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      stop = true;
      t.join();
      if (!r.verified) return 1;
      secs.push_back(r.seconds);
      sniffed = count;
    }
    dev.stop();
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    if (sniffed != r.frames.tx_frames + r.frames.rx_frames)
      std::fprintf(stderr, "bench_flash: the bus saw %llu frames, the host counted %llu\n",
                   static_cast<unsigned long long>(sniffed),
                   static_cast<unsigned long long>(r.frames.tx_frames + r.frames.rx_frames));
    std::sort(secs.begin(), secs.end());
    const auto frames = sniffed;
    std::printf("BENCH flash_frames %llu frames\n", static_cast<unsigned long long>(frames));
    std::printf("BENCH flash_frames_min %llu frames\n",
                static_cast<unsigned long long>(r.frames_min));
    std::printf("BENCH flash_frames_ratio %.3f (target <= 1.2)\n",
                static_cast<double>(frames) / static_cast<double>(r.frames_min));
    std::printf("BENCH flash_seconds_sim %.3f s\n", secs[secs.size() / 2]);
    return static_cast<double>(frames) <= 1.2 * static_cast<double>(r.frames_min) ? 0 : 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bench_flash: %s\n", e.what());
    return 1;
  }
}
