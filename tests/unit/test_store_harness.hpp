// strapcal tests — power-cut harness for the parameter store, shared by test_store.cpp and
// tests/bench/bench_store.cpp. Header-only; uses FlashEmul (flash_emul.hpp).
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "flash_emul.hpp"
#include "sc/crc32c.h"
#include "sc/image.h"
#include "sc/params.h"
#include "sc/store.h"

namespace sc_test {

// A valid parameter image whose content depends on `cal_id` (so two images differ in many
// bytes, CRC included).
inline std::vector<uint8_t> make_image(uint32_t cal_id) {
  sc_params_t p;
  sc_params_identity(&p, 9.80665 / 4096.0, 0.001065);
  p.cal_id = cal_id;
  std::snprintf(p.serial, sizeof(p.serial), "SN%08u", unsigned(cal_id));
  for (int i = 0; i < SC_AXES; ++i) {
    p.acc.bias[i][0] = 0.01 * (i + 1) * double(cal_id % 97u);
    p.gyr.bias[i][0] = 1e-4 * (i + 1) * double(cal_id % 89u);
    p.gyr.m[i][i] = 1.0 + 1e-4 * double(cal_id % 13u);
  }
  sc_cal_t cal;
  if (sc_cal_from_params(&p, &cal) != SC_OK) throw std::runtime_error("make_image: quantise");
  std::vector<uint8_t> img(SC_IMAGE_SIZE);
  size_t len = 0;
  if (sc_image_encode(&cal, img.data(), img.size(), &len) != SC_OK || len != SC_IMAGE_SIZE)
    throw std::runtime_error("make_image: encode");
  return img;
}

// The same set as a version 1 image (what older firmware stored): bytes 0..299 of version 2
// under the version 1 header, with its CRC (docs/image.md).
inline std::vector<uint8_t> to_v1(const std::vector<uint8_t> &v2) {
  std::vector<uint8_t> v1(v2.begin(), v2.begin() + 300);
  v1[4] = 1;
  v1[5] = 0;
  v1[6] = uint8_t(SC_IMAGE_V1_SIZE & 0xFFu);
  v1[7] = uint8_t(SC_IMAGE_V1_SIZE >> 8);
  const uint32_t crc = sc_crc32c(v1.data(), 300);
  for (int i = 0; i < 4; ++i) v1.push_back(uint8_t(crc >> (8 * i)));
  return v1;
}
inline std::vector<uint8_t> make_image_v1(uint32_t cal_id) { return to_v1(make_image(cal_id)); }

inline sc_field_bias_t make_field(int32_t v) {
  sc_field_bias_t b{};
  for (int i = 0; i < SC_AXES; ++i) {
    b.bias_rad_s[i] = v * (i + 1);
    b.sigma_rad_s[i] = 100 + v % 1000;
  }
  b.source = SC_FIELD_SRC_REVERSAL2;
  return b;
}

inline bool same_field(const sc_field_bias_t &a, const sc_field_bias_t &b) {
  for (int i = 0; i < SC_AXES; ++i)
    if (a.bias_rad_s[i] != b.bias_rad_s[i] || a.sigma_rad_s[i] != b.sigma_rad_s[i]) return false;
  return a.source == b.source;
}

// What mount finds.
struct Found {
  sc_status_t mount = SC_ERR_STATE;
  sc_status_t img_st = SC_ERR_STATE;
  std::vector<uint8_t> img;
  sc_status_t field_st = SC_ERR_STATE;
  sc_field_bias_t field{};
  sc_store_status_t status{};
};

inline Found mount_and_read(FlashEmul &f, sc_store_t *st) {
  Found r;
  sc_flash_t fl = f.flash();
  r.mount = sc_store_mount(st, &fl);
  if (r.mount != SC_OK) return r;
  r.img.assign(SC_IMAGE_MAX_SIZE, 0);
  uint32_t len = 0;
  r.img_st = sc_store_image_read(st, r.img.data(), uint32_t(r.img.size()), &len);
  if (r.img_st != SC_OK)
    r.img.clear();
  else
    r.img.resize(len);  // the stored image's own length (version 1: 304, version 2: 400)
  r.field_st = sc_store_field_read(st, &r.field);
  sc_store_status(st, &r.status);
  return r;
}

struct PowercutReport {
  uint64_t points = 0;    // mutating steps of one full write
  uint64_t survived = 0;  // steps at which every cut variant left old-or-new and recovered
  std::vector<std::string> failures;
};

// Cut the power at every mutating step of a write, in two variants per step (cut before the
// step; step torn: partially applied), reboot, and check: the active data is exactly the old or
// exactly the new set, never none where there was one, the other kind of data is untouched, and
// the store recovers (a further write succeeds and reads back). `field` selects a field-bias
// write instead of an image write; `prefill` field records are written first (so that a
// garbage collection can be provoked: pass records_per_sector - 1 + ... as needed). `v1_old`:
// the images stored before the write are version 1 (older firmware's), the one written is
// version 2 (a firmware update, then a new calibration).
inline PowercutReport powercut(uint32_t sector_size, uint32_t prog_unit, bool field,
                               bool two_old_images, uint32_t prefill, uint32_t seed = 7,
                               bool v1_old = false) {
  PowercutReport rep;
  FlashEmul base(sector_size, 4, prog_unit, seed);
  sc_store_t st;
  sc_flash_t fl = base.flash();
  if (sc_store_mount(&st, &fl) != SC_OK) throw std::runtime_error("mount");
  const auto img_a = v1_old ? make_image_v1(1001) : make_image(1001);
  const auto img_b = v1_old ? make_image_v1(2002) : make_image(2002);
  const auto img_new = make_image(3003);
  const auto img_after = make_image(4004);
  if (sc_store_image_write(&st, img_a.data(), uint32_t(img_a.size())) != SC_OK)
    throw std::runtime_error("write a");
  if (two_old_images && sc_store_image_write(&st, img_b.data(), uint32_t(img_b.size())) != SC_OK)
    throw std::runtime_error("write b");
  const auto &img_old = two_old_images ? img_b : img_a;
  for (uint32_t i = 0; i < prefill; ++i) {
    sc_field_bias_t b = make_field(int32_t(10 + i));
    if (sc_store_field_write(&st, &b) != SC_OK) throw std::runtime_error("prefill");
  }
  const bool had_field = prefill > 0;
  const sc_field_bias_t f_old = make_field(int32_t(10 + prefill - 1)), f_new = make_field(-777),
                        f_after = make_field(4242);

  // The number of mutating steps of one full write.
  uint64_t n_ops = 0;
  {
    FlashEmul f = base;
    sc_store_t s2;
    sc_flash_t fl2 = f.flash();
    sc_store_mount(&s2, &fl2);
    uint64_t o0 = f.ops();
    sc_status_t r = field ? sc_store_field_write(&s2, &f_new)
                          : sc_store_image_write(&s2, img_new.data(), uint32_t(img_new.size()));
    if (r != SC_OK) throw std::runtime_error("clean write");
    n_ops = f.ops() - o0;
  }
  rep.points = n_ops;
  for (uint64_t k = 0; k < n_ops; ++k) {
    bool ok = true;
    for (int torn = 0; torn < 2; ++torn) {
      FlashEmul f = base;
      sc_store_t s2;
      sc_flash_t fl2 = f.flash();
      sc_store_mount(&s2, &fl2);
      f.cut_after(k, torn != 0);
      sc_status_t r = field ? sc_store_field_write(&s2, &f_new)
                            : sc_store_image_write(&s2, img_new.data(), uint32_t(img_new.size()));
      std::string where = "step " + std::to_string(k) + (torn ? " torn" : " cut");
      if (r == SC_OK) {
        ok = false;
        rep.failures.push_back(where + ": write reported success after a power cut");
      }
      f.reboot();
      Found got = mount_and_read(f, &s2);
      if (got.mount != SC_OK || got.img_st != SC_OK) {
        ok = false;
        rep.failures.push_back(where + ": no image after reboot");
        continue;
      }
      if (field) {
        if (got.img != img_old) {
          ok = false;
          rep.failures.push_back(where + ": image changed by a field write");
        }
        bool is_old = had_field && got.field_st == SC_OK && same_field(got.field, f_old);
        bool is_new = got.field_st == SC_OK && same_field(got.field, f_new);
        bool none_ok = !had_field && got.field_st == SC_ERR_EMPTY;
        if (!is_old && !is_new && !none_ok) {
          ok = false;
          rep.failures.push_back(where + ": field bias neither old nor new");
        }
      } else {
        if (got.img != img_old && got.img != img_new) {
          ok = false;
          rep.failures.push_back(where + ": image neither old nor new");
        }
        if (had_field && (got.field_st != SC_OK || !same_field(got.field, f_old))) {
          ok = false;
          rep.failures.push_back(where + ": field bias changed by an image write");
        }
      }
      // Recovery: the next write works and reads back after another reboot.
      sc_status_t r2 =
          field ? sc_store_field_write(&s2, &f_after)
                : sc_store_image_write(&s2, img_after.data(), uint32_t(img_after.size()));
      Found again = mount_and_read(f, &s2);
      bool rec_ok = r2 == SC_OK && again.img_st == SC_OK &&
                    (field ? (again.field_st == SC_OK && same_field(again.field, f_after))
                           : again.img == img_after);
      if (!rec_ok) {
        ok = false;
        rep.failures.push_back(where + ": no recovery (next write failed)");
      }
      if (f.violations() || f.reprograms()) {
        ok = false;
        rep.failures.push_back(where + ": NOR rule violated or unit reprogrammed");
      }
    }
    if (ok) ++rep.survived;
  }
  return rep;
}

}  // namespace sc_test
