// strapcal bench — parameter store: power cut at every step of a full image write and of field
// writes (test_store_harness.hpp), a long random storm of cuts, and endurance figures.
#include <cstdio>
#include <random>
#include <vector>

#include "flash_emul.hpp"
#include "sc/store.h"
#include "test_store_harness.hpp"

using namespace sc_test;

namespace {

void bench(const char *name, double v, const char *unit = "") {
  std::printf("BENCH %s %.6g %s\n", name, v, unit);
}

// Random storm: many writes of both kinds on one flash, each cut at a random step (sometimes
// torn) or not at all; after every reboot the data must be the last committed or the new one.
uint64_t storm(uint32_t unit, uint32_t iterations, uint64_t *bad) {
  FlashEmul f(1024, 4, unit, 99);
  sc_store_t st;
  sc_flash_t fl = f.flash();
  sc_store_mount(&st, &fl);
  std::mt19937 rng(4);
  std::vector<uint8_t> img_cur = make_image(1);
  sc_store_image_write(&st, img_cur.data(), uint32_t(img_cur.size()));
  sc_field_bias_t fb_cur = make_field(1);
  sc_store_field_write(&st, &fb_cur);
  uint64_t ok = 0;
  *bad = 0;
  for (uint32_t it = 0; it < iterations; ++it) {
    bool field = rng() % 2;
    bool cut = rng() % 4 != 0;
    if (cut) f.cut_after(rng() % 90, rng() % 2);
    auto img_new = make_image(100 + it);
    auto fb_new = make_field(int32_t(100 + it));
    sc_status_t r = field ? sc_store_field_write(&st, &fb_new)
                          : sc_store_image_write(&st, img_new.data(), uint32_t(img_new.size()));
    f.reboot();
    Found got = mount_and_read(f, &st);
    bool good = got.img_st == SC_OK && got.field_st == SC_OK;
    if (good && field) {
      good = got.img == img_cur &&
             (same_field(got.field, fb_cur) || same_field(got.field, fb_new)) &&
             (r != SC_OK || same_field(got.field, fb_new));
      if (same_field(got.field, fb_new)) fb_cur = fb_new;
    } else if (good) {
      good = same_field(got.field, fb_cur) && (got.img == img_cur || got.img == img_new) &&
             (r != SC_OK || got.img == img_new);
      if (got.img == img_new) img_cur = img_new;
    }
    if (good && f.violations() == 0 && f.reprograms() == 0)
      ++ok;
    else
      ++*bad;
  }
  return ok;
}

}  // namespace

int main() {
  // Every mutating step of a full image write (STM32F4: 32-bit words; L4: 64-bit double words),
  // each step cut before it and torn during it, with one or two older images present.
  uint64_t points = 0, survived = 0;
  for (bool two : {false, true}) {
    auto rep = powercut(16384, 4, false, two, 3);
    points = rep.points;  // the steps of one full write
    survived = rep.survived;
    if (rep.survived != rep.points) break;
  }
  bench("store_powercut_points", double(points), "steps");
  bench("store_powercut_survived", double(survived), "steps");
  auto rep8 = powercut(16384, 8, false, true, 3);
  bench("store_powercut_points_dword", double(rep8.points), "steps");
  bench("store_powercut_survived_dword", double(rep8.survived), "steps");
  uint64_t fp = 0, fs = 0;
  for (uint32_t unit : {4u, 8u})
    for (uint32_t prefill : {0u, 1u, 25u}) {  // first record, append, garbage collection
      auto r = powercut(1024, unit, true, true, prefill);
      fp += r.points;
      fs += r.survived;
    }
  bench("store_field_powercut_points", double(fp), "steps");
  bench("store_field_powercut_survived", double(fs), "steps");
  uint64_t bad = 0;
  uint64_t ok = storm(4, 3000, &bad);
  bench("store_random_cut_cycles", double(ok + bad), "writes");
  bench("store_random_cut_survived", double(ok), "writes");

  // Endurance: measured field updates per erase, then the budget at 10k cycles per sector.
  for (uint32_t sector : {2048u, 16384u, 131072u}) {
    FlashEmul f(sector, 4, 8);
    sc_store_t st;
    sc_flash_t fl = f.flash();
    sc_store_mount(&st, &fl);
    const uint32_t n = 20 * ((sector - 16) / 40);  // 20 sectors' worth: 20 erases
    for (uint32_t i = 0; i < n; ++i) {
      sc_field_bias_t b = make_field(int32_t(i));
      if (sc_store_field_write(&st, &b) != SC_OK) return 1;
    }
    double per_erase = double(n) / double(f.erases(2) + f.erases(3));
    char name[96];
    std::snprintf(name, sizeof name, "store_field_updates_per_erase_%uk", sector / 1024);
    bench(name, per_erase, "updates");
    std::snprintf(name, sizeof name, "store_field_updates_at_10k_cycles_%uk", sector / 1024);
    bench(name, per_erase * 2 * 10000, "updates");  // two sectors, used alternately
  }
  bench("store_image_writes_at_10k_cycles", 2 * 10000, "writes");  // two slots alternate
  return (survived == points && rep8.survived == rep8.points && fs == fp && bad == 0) ? 0 : 1;
}
