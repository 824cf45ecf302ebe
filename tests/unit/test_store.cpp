// strapcal — parameter store on emulated NOR flash: round trips, power cuts at every step,
// bit flips, field-bias log with garbage collection, erase counts, end of life.
#include <gtest/gtest.h>

#include <random>

#include "flash_emul.hpp"
#include "sc/store.h"
#include "test_store_harness.hpp"

using sc_test::FlashEmul;
using sc_test::make_field;
using sc_test::make_image;
using sc_test::mount_and_read;
using sc_test::same_field;

namespace {

struct Dev {
  FlashEmul f;
  sc_store_t st{};
  explicit Dev(uint32_t sector = 1024, uint32_t unit = 8) : f(sector, 4, unit) {}
  sc_status_t mount() {
    sc_flash_t fl = f.flash();
    return sc_store_mount(&st, &fl);
  }
  sc_status_t write(const std::vector<uint8_t> &img) {
    return sc_store_image_write(&st, img.data(), uint32_t(img.size()));
  }
  std::vector<uint8_t> read(sc_status_t *out = nullptr) {
    std::vector<uint8_t> b(SC_IMAGE_MAX_SIZE);
    uint32_t len = 0;
    sc_status_t r = sc_store_image_read(&st, b.data(), uint32_t(b.size()), &len);
    if (out) *out = r;
    if (r != SC_OK)
      b.clear();
    else
      b.resize(len);
    return b;
  }
  sc_store_status_t status() {
    sc_store_status_t s;
    sc_store_status(&st, &s);
    return s;
  }
};

}  // namespace

TEST(Store, BlankFlashMountsEmpty) {
  Dev d;
  ASSERT_EQ(d.mount(), SC_OK);
  sc_status_t r;
  EXPECT_TRUE(d.read(&r).empty());
  EXPECT_EQ(r, SC_ERR_EMPTY);
  sc_field_bias_t b;
  EXPECT_EQ(sc_store_field_read(&d.st, &b), SC_ERR_EMPTY);
  auto s = d.status();
  EXPECT_EQ(s.active_slot, -1);
  EXPECT_EQ(s.corrupt_slot_count, 0u);
  EXPECT_EQ(s.corrupt_field_count, 0u);
  EXPECT_EQ(s.erase_count_lost, 0u);
}

TEST(Store, RejectsBadGeometry) {
  sc_store_t st;
  FlashEmul small(256, 4, 8), few(1024, 3, 8), odd(1024, 4, 2);
  sc_flash_t a = small.flash(), b = few.flash(), c = odd.flash();
  EXPECT_EQ(sc_store_mount(&st, &a), SC_ERR_ARG);
  EXPECT_EQ(sc_store_mount(&st, &b), SC_ERR_ARG);
  EXPECT_EQ(sc_store_mount(&st, &c), SC_ERR_ARG);
  EXPECT_EQ(sc_store_mount(nullptr, &a), SC_ERR_ARG);
}

TEST(Store, RoundTripAlternatesSlotsAndSurvivesRemount) {
  for (uint32_t unit : {4u, 8u}) {
    Dev d(1024, unit);
    ASSERT_EQ(d.mount(), SC_OK);
    int32_t last_slot = -1;
    for (uint32_t i = 1; i <= 5; ++i) {
      auto img = make_image(i);
      ASSERT_EQ(d.write(img), SC_OK);
      EXPECT_EQ(d.read(), img);  // byte-identical
      auto s = d.status();
      EXPECT_EQ(s.image_seq, i);
      EXPECT_NE(s.active_slot, last_slot);  // writes alternate between the slots
      last_slot = s.active_slot;
      ASSERT_EQ(d.mount(), SC_OK);  // reboot
      EXPECT_EQ(d.read(), img);
      EXPECT_EQ(d.status().image_seq, i);
    }
    EXPECT_EQ(d.f.violations(), 0u);
    EXPECT_EQ(d.f.reprograms(), 0u);
  }
}

TEST(Store, BadImageIsRefusedAndChangesNothing) {
  Dev d;
  ASSERT_EQ(d.mount(), SC_OK);
  auto good = make_image(7);
  ASSERT_EQ(d.write(good), SC_OK);
  auto before = d.f.mem();
  auto bad = make_image(8);
  bad[40] ^= 0x01;  // CRC no longer matches
  EXPECT_EQ(d.write(bad), SC_ERR_CRC);
  EXPECT_EQ(sc_store_image_write(&d.st, good.data(), 100), SC_ERR_LENGTH);
  EXPECT_EQ(d.f.mem(), before);
  EXPECT_EQ(d.read(), good);
}

TEST(Store, StepwiseWriteCountsStepsAndRefusesASecondWrite) {
  Dev d(1024, 4);
  ASSERT_EQ(d.mount(), SC_OK);
  auto img = make_image(9);
  ASSERT_EQ(sc_store_image_write_start(&d.st, img.data(), uint32_t(img.size())), SC_OK);
  uint32_t total = sc_store_steps_total(&d.st);
  // erase + 4 header units + (16 + 400)/4 body units + verify + commit
  EXPECT_EQ(total, 1u + 4u + 104u + 2u);
  sc_field_bias_t fb = make_field(3);
  EXPECT_EQ(sc_store_image_write_start(&d.st, img.data(), uint32_t(img.size())), SC_ERR_BUSY);
  EXPECT_EQ(sc_store_field_write_start(&d.st, &fb), SC_ERR_BUSY);
  uint32_t steps = 0;
  int done = 0;
  while (!done) {
    ASSERT_EQ(sc_store_step(&d.st, &done), SC_OK);
    ++steps;
    if (!done) {  // not active before the last step
      sc_status_t r;
      d.read(&r);
      EXPECT_EQ(r, SC_ERR_EMPTY);
    }
  }
  EXPECT_EQ(steps, total);
  EXPECT_EQ(d.read(), img);
  EXPECT_EQ(sc_store_step(&d.st, &done), SC_ERR_STATE);
}

// Power cut at every erase and every program unit of a full image write, cut before the step or
// with the step torn; reboot; old or new, never a mixture, never none; the store recovers.
TEST(Store, PowerCutAtEveryStepOfAnImageWrite) {
  for (uint32_t unit : {4u, 8u}) {
    for (bool two : {false, true}) {
      auto rep = sc_test::powercut(1024, unit, false, two, 3);
      // erase + header units + body units ((16 + 400) / unit) + commit
      EXPECT_EQ(rep.points, unit == 4 ? 110u : 56u);
      EXPECT_EQ(rep.survived, rep.points) << "unit " << unit;
      for (size_t i = 0; i < rep.failures.size() && i < 10; ++i) ADD_FAILURE() << rep.failures[i];
    }
  }
}

// A firmware update: the flash holds version 1 images written by the old firmware. The new one
// mounts them, reads them back byte for byte (304 bytes), writes a version 2 image in the same
// steps as ever for a version 1 one, and a power cut at any step of the first version 2 write
// leaves the version 1 image or the new one, never none.
TEST(Store, Version1RecordsStayReadableAcrossAnUpdate) {
  Dev d(1024, 4);
  ASSERT_EQ(d.mount(), SC_OK);
  const auto old1 = sc_test::make_image_v1(41), old2 = sc_test::make_image_v1(42);
  ASSERT_EQ(old1.size(), SC_IMAGE_V1_SIZE);
  ASSERT_EQ(sc_store_image_write_start(&d.st, old1.data(), uint32_t(old1.size())), SC_OK);
  // erase + 4 header units + (16 + 304)/4 body units + verify + commit: the old layout exactly
  EXPECT_EQ(sc_store_steps_total(&d.st), 1u + 4u + 80u + 2u);
  int done = 0;
  while (!done) ASSERT_EQ(sc_store_step(&d.st, &done), SC_OK);
  ASSERT_EQ(d.write(old2), SC_OK);
  ASSERT_EQ(d.mount(), SC_OK);  // "after the update"
  EXPECT_EQ(d.read(), old2);
  const auto v2 = make_image(43);
  ASSERT_EQ(d.write(v2), SC_OK);
  EXPECT_EQ(d.read(), v2);
  ASSERT_EQ(d.mount(), SC_OK);
  EXPECT_EQ(d.read(), v2);
  for (uint32_t unit : {4u, 8u}) {
    for (bool two : {false, true}) {
      auto rep = sc_test::powercut(1024, unit, false, two, 3, 7, true);
      EXPECT_EQ(rep.points, unit == 4 ? 110u : 56u);
      EXPECT_EQ(rep.survived, rep.points) << "unit " << unit;
      for (size_t i = 0; i < rep.failures.size() && i < 10; ++i) ADD_FAILURE() << rep.failures[i];
    }
  }
}

TEST(Store, PowerCutAtEveryStepOfAFieldWrite) {
  // records per 1024-byte sector: (1024 - 16) / 40 = 25
  for (uint32_t unit : {4u, 8u}) {
    for (uint32_t prefill : {0u, 1u, 5u, 25u, 50u}) {  // first write, append, GC, GC back
      auto rep = sc_test::powercut(1024, unit, true, true, prefill);
      EXPECT_GT(rep.points, 0u);
      EXPECT_EQ(rep.survived, rep.points) << "unit " << unit << " prefill " << prefill;
      for (size_t i = 0; i < rep.failures.size() && i < 10; ++i) ADD_FAILURE() << rep.failures[i];
    }
  }
}

// A flipped bit anywhere in a slot's header, image or commit unit: that slot is ignored and
// counted, the other one serves.
TEST(Store, BitFlipInEitherSlotFallsBackAndIsCounted) {
  Dev d(1024, 8);
  ASSERT_EQ(d.mount(), SC_OK);
  auto a = make_image(11), b = make_image(12);
  ASSERT_EQ(d.write(a), SC_OK);
  ASSERT_EQ(d.write(b), SC_OK);  // slot 0 = a (older), slot 1 = b (active)
  const int32_t active = d.status().active_slot;
  const auto pristine = d.f.mem();
  const uint32_t used = 16 + 16 + 304 + 8;  // sector header, slot header, image, commit
  std::mt19937 rng(5);
  std::uniform_int_distribution<uint32_t> pos(16, used - 1), bit(0, 7);
  for (int trial = 0; trial < 300; ++trial) {
    d.f.mem() = pristine;
    uint32_t slot = uint32_t(trial % 2);
    d.f.flip_bit(slot * 1024 + pos(rng), bit(rng));
    ASSERT_EQ(d.mount(), SC_OK);
    auto s = d.status();
    EXPECT_EQ(s.corrupt_slot_count, 1u) << "trial " << trial;
    if (int32_t(slot) == active) {
      EXPECT_EQ(d.read(), a);
      EXPECT_EQ(s.image_seq, 1u);
    } else {
      EXPECT_EQ(d.read(), b);
    }
    // The next write goes to the damaged slot (not active) and heals it.
    auto c = make_image(13);
    ASSERT_EQ(d.write(c), SC_OK);
    ASSERT_EQ(d.mount(), SC_OK);
    EXPECT_EQ(d.read(), c);
    EXPECT_EQ(d.status().corrupt_slot_count, 0u);
  }
}

// A flip in the active slot after mount is caught at read time: counted, and the other slot
// takes over.
TEST(Store, BitFlipAfterMountIsCaughtOnRead) {
  Dev d(1024, 4);
  ASSERT_EQ(d.mount(), SC_OK);
  auto a = make_image(21), b = make_image(22);
  ASSERT_EQ(d.write(a), SC_OK);
  ASSERT_EQ(d.write(b), SC_OK);
  d.f.flip_bit(uint32_t(d.status().active_slot) * 1024 + 100, 3);
  sc_status_t r;
  d.read(&r);
  EXPECT_EQ(r, SC_ERR_CRC);
  EXPECT_EQ(d.status().corrupt_slot_count, 1u);
  EXPECT_EQ(d.read(), a);
}

TEST(Store, FieldLogAcrossManyGarbageCollections) {
  Dev d(512, 8);  // (512 - 16) / 40 = 12 records per sector
  ASSERT_EQ(d.mount(), SC_OK);
  auto img = make_image(5);
  ASSERT_EQ(d.write(img), SC_OK);
  const auto img_sectors = std::vector<uint8_t>(d.f.mem().begin(), d.f.mem().begin() + 1024);
  for (int i = 0; i < 100; ++i) {
    auto fb = make_field(i * 1000 - 50000);
    ASSERT_EQ(sc_store_field_write(&d.st, &fb), SC_OK);
    if (i % 7 == 0) {
      ASSERT_EQ(d.mount(), SC_OK);
    }
    sc_field_bias_t got;
    ASSERT_EQ(sc_store_field_read(&d.st, &got), SC_OK);
    EXPECT_TRUE(same_field(got, fb));
  }
  ASSERT_EQ(d.mount(), SC_OK);
  auto s = d.status();
  EXPECT_EQ(s.field_seq, 100u);
  EXPECT_EQ(s.field_per_sector, 12u);
  // 100 records, 12 per sector: sector 2 erased for records 1, 25, 49, 73, 97; sector 3 for 13...
  EXPECT_EQ(d.f.erases(2) + d.f.erases(3), 9u);
  // The store's own counts: exact, except that the never-erased sector 3 was estimated from its
  // partner at the first mounts (blank header), which errs on the side of more wear by one.
  EXPECT_GE(s.erase_count[2] + s.erase_count[3], 9u);
  EXPECT_LE(s.erase_count[2] + s.erase_count[3], 10u);
  EXPECT_EQ(s.erase_count[2], d.f.erases(2));
  // The image sectors were never touched by the field updates.
  EXPECT_TRUE(std::equal(img_sectors.begin(), img_sectors.end(), d.f.mem().begin()));
  EXPECT_EQ(d.read(), img);
  EXPECT_EQ(d.f.violations(), 0u);
  EXPECT_EQ(d.f.reprograms(), 0u);
}

TEST(Store, FieldRecordFlipFallsBackToThePreviousRecord) {
  Dev d(1024, 4);
  ASSERT_EQ(d.mount(), SC_OK);
  auto f1 = make_field(111), f2 = make_field(222);
  ASSERT_EQ(sc_store_field_write(&d.st, &f1), SC_OK);
  ASSERT_EQ(sc_store_field_write(&d.st, &f2), SC_OK);
  const auto pristine = d.f.mem();
  for (uint32_t off = 0; off < 40; ++off) {
    d.f.mem() = pristine;
    d.f.flip_bit(2 * 1024 + 16 + 40 + off, off % 8);  // the second (newest) record
    ASSERT_EQ(d.mount(), SC_OK);
    sc_field_bias_t got;
    ASSERT_EQ(sc_store_field_read(&d.st, &got), SC_OK);
    EXPECT_TRUE(same_field(got, f1)) << "offset " << off;
    EXPECT_EQ(d.status().corrupt_field_count, 1u);
    // the next record is appended after the damaged one
    auto f3 = make_field(333);
    ASSERT_EQ(sc_store_field_write(&d.st, &f3), SC_OK);
    ASSERT_EQ(d.mount(), SC_OK);
    ASSERT_EQ(sc_store_field_read(&d.st, &got), SC_OK);
    EXPECT_TRUE(same_field(got, f3));
  }
}

TEST(Store, EraseCountsPersistAndOnlyGrow) {
  Dev d(1024, 8);
  ASSERT_EQ(d.mount(), SC_OK);
  for (uint32_t i = 1; i <= 10; ++i) ASSERT_EQ(d.write(make_image(i)), SC_OK);
  ASSERT_EQ(d.mount(), SC_OK);
  auto s = d.status();
  EXPECT_EQ(s.erase_count[0], 5u);
  EXPECT_EQ(s.erase_count[1], 5u);
  EXPECT_EQ(d.f.erases(0), 5u);
  // A header destroyed (e.g. cut right after an erase): estimated from the partner, counted.
  d.f.flip_bit(0 + 5, 2);
  ASSERT_EQ(d.mount(), SC_OK);
  s = d.status();
  EXPECT_EQ(s.erase_count_lost, 1u);
  EXPECT_EQ(s.erase_count[0], 5u);
}

// End of life: erases leave stuck bits; the blank check after the erase fails, the write
// reports SC_ERR_FLASH, the previous data stays active, the failure is counted.
TEST(Store, WornSectorFailsCleanlyAndKeepsTheOldData) {
  Dev d(1024, 8);
  ASSERT_EQ(d.mount(), SC_OK);
  auto a = make_image(31), b = make_image(32);
  ASSERT_EQ(d.write(a), SC_OK);
  auto f1 = make_field(5);
  ASSERT_EQ(sc_store_field_write(&d.st, &f1), SC_OK);
  d.f.wear_limit(1);             // every sector erased once already is now worn out
  EXPECT_EQ(d.write(b), SC_OK);  // slot 1 was never erased: still fine
  auto c = make_image(33);
  EXPECT_EQ(d.write(c), SC_ERR_FLASH);  // slot 0 is worn
  EXPECT_EQ(d.read(), b);
  EXPECT_GE(d.status().flash_error_count, 1u);
  ASSERT_EQ(d.mount(), SC_OK);
  EXPECT_EQ(d.read(), b);
  // field: fill sector 2 until a GC into (never erased) sector 3, then back into worn sector 2
  sc_field_bias_t last = f1;
  sc_status_t r = SC_OK;
  int i = 0;
  for (; i < 100 && r == SC_OK; ++i) {
    auto fb = make_field(1000 + i);
    r = sc_store_field_write(&d.st, &fb);
    if (r == SC_OK) last = fb;
  }
  EXPECT_EQ(r, SC_ERR_FLASH);
  ASSERT_EQ(d.mount(), SC_OK);
  sc_field_bias_t got;
  ASSERT_EQ(sc_store_field_read(&d.st, &got), SC_OK);
  EXPECT_TRUE(same_field(got, last));
  EXPECT_EQ(d.f.violations(), 0u);
}
