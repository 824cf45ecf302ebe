// strapcal tests — NOR-flash emulator behind sc_flash_t (sc/port.h), header-only.
//
// Enforces the NOR rules the store relies on, exactly as sc/port.h states them:
//  - erase sets a whole sector to 0xFF;
//  - program works in prog_unit-byte units at prog_unit-aligned addresses, only clears bits;
//    a unit that would need a 0 -> 1 transition is refused (SC_ERR_FLASH), nothing changes,
//    and `violations()` counts it (a correct store never triggers one);
//  - out-of-range or misaligned accesses are SC_ERR_ARG and counted as violations too;
//  - `reprograms()` counts programs of a unit that was not fully erased (allowed by the NOR
//    rule, but refused by e.g. the STM32L4's double-word programming: a portable store keeps
//    it at zero).
// Fault injection:
//  - cut_after(n): the next n mutating operations (erase, or program of one unit) succeed,
//    then the power is "cut": every later operation fails and changes nothing, until reboot().
//    With torn = true the (n+1)-th operation is applied partially before the cut: a program
//    clears a random subset of the bits it should clear, an erase sets a random subset of the
//    bytes to 0xFF (as an interrupted erase leaves a sector).
//  - flip_bit(addr, bit): a retention error.
//  - wear_limit(n): an erase of a sector that has already been erased n times leaves a few
//    random bits stuck at 0 (end of life), so a later program or a blank check fails.
// Usage: FlashEmul f(2048, 4, 8); sc_flash_t fl = f.flash(); sc_store_mount(&st, &fl);
#pragma once

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "sc/port.h"

namespace sc_test {

class FlashEmul {
 public:
  FlashEmul(uint32_t sector_size, uint32_t sector_count, uint32_t prog_unit, uint32_t seed = 1)
      : sector_size_(sector_size),
        sector_count_(sector_count),
        prog_unit_(prog_unit),
        mem_(size_t(sector_size) * sector_count, 0xFF),
        erases_(sector_count, 0),
        rng_(seed) {}

  // The port table entry; ctx points at this object (do not move it while in use).
  sc_flash_t flash() {
    sc_flash_t f{};
    f.sector_size = sector_size_;
    f.sector_count = sector_count_;
    f.prog_unit = prog_unit_;
    f.read = &FlashEmul::read_cb;
    f.erase = &FlashEmul::erase_cb;
    f.program = &FlashEmul::program_cb;
    f.ctx = this;
    return f;
  }

  // Fault injection.
  void cut_after(uint64_t n, bool torn = false) {
    cut_armed_ = true;
    cut_left_ = n;
    torn_ = torn;
  }
  void reboot() {
    cut_armed_ = false;
    dead_ = false;
  }
  bool dead() const { return dead_; }
  void flip_bit(uint32_t addr, unsigned bit) { mem_.at(addr) ^= uint8_t(1u << (bit & 7u)); }
  void wear_limit(uint32_t n) { wear_limit_ = n; }

  // Inspection.
  uint64_t ops() const { return ops_; }  // mutating operations done (erase or one unit)
  uint64_t violations() const { return violations_; }
  uint64_t reprograms() const { return reprograms_; }
  uint32_t erases(uint32_t sector) const { return erases_.at(sector); }
  std::vector<uint8_t> &mem() { return mem_; }
  const std::vector<uint8_t> &mem() const { return mem_; }
  uint32_t sector_size() const { return sector_size_; }
  uint32_t prog_unit() const { return prog_unit_; }

 private:
  // True when the operation may proceed; handles the power cut (and tells whether to tear).
  bool begin_op(bool *tear) {
    *tear = false;
    if (dead_) return false;
    if (cut_armed_) {
      if (cut_left_ == 0) {
        dead_ = true;
        *tear = torn_;
        return torn_;
      }
      --cut_left_;
    }
    ++ops_;
    return true;
  }

  static sc_status_t read_cb(void *ctx, uint32_t addr, uint8_t *buf, uint32_t len) {
    auto *self = static_cast<FlashEmul *>(ctx);
    if (self->dead_) return SC_ERR_FLASH;
    if (uint64_t(addr) + len > self->mem_.size() || (!buf && len)) {
      ++self->violations_;
      return SC_ERR_ARG;
    }
    if (len) std::memcpy(buf, self->mem_.data() + addr, len);
    return SC_OK;
  }

  static sc_status_t erase_cb(void *ctx, uint32_t sector) {
    auto *self = static_cast<FlashEmul *>(ctx);
    if (sector >= self->sector_count_) {
      ++self->violations_;
      return SC_ERR_ARG;
    }
    bool tear = false;
    if (!self->begin_op(&tear)) return SC_ERR_FLASH;
    uint8_t *p = self->mem_.data() + size_t(sector) * self->sector_size_;
    if (tear) {
      std::bernoulli_distribution half(0.5);
      for (uint32_t i = 0; i < self->sector_size_; ++i)
        if (half(self->rng_)) p[i] = 0xFF;
      return SC_ERR_FLASH;
    }
    std::memset(p, 0xFF, self->sector_size_);
    if (self->wear_limit_ && self->erases_[sector] >= self->wear_limit_) {
      std::uniform_int_distribution<uint32_t> pos(0, self->sector_size_ * 8u - 1u);
      for (int k = 0; k < 4; ++k) {
        uint32_t b = pos(self->rng_);
        p[b / 8u] = uint8_t(p[b / 8u] & ~(1u << (b % 8u)));
      }
    }
    ++self->erases_[sector];
    return SC_OK;
  }

  static sc_status_t program_cb(void *ctx, uint32_t addr, const uint8_t *buf, uint32_t len) {
    auto *self = static_cast<FlashEmul *>(ctx);
    const uint32_t u = self->prog_unit_;
    if (!buf || len == 0 || addr % u || len % u || uint64_t(addr) + len > self->mem_.size()) {
      ++self->violations_;
      return SC_ERR_ARG;
    }
    for (uint32_t off = 0; off < len; off += u) {
      uint8_t *p = self->mem_.data() + addr + off;
      const uint8_t *src = buf + off;
      for (uint32_t i = 0; i < u; ++i) {
        if ((p[i] & src[i]) != src[i]) {  // a 0 -> 1 transition: NOR cannot do it
          ++self->violations_;
          return SC_ERR_FLASH;
        }
      }
      bool tear = false;
      if (!self->begin_op(&tear)) return SC_ERR_FLASH;
      for (uint32_t i = 0; i < u; ++i)
        if (p[i] != 0xFF) {
          ++self->reprograms_;
          break;
        }
      if (tear) {
        std::bernoulli_distribution half(0.5);
        for (uint32_t i = 0; i < u; ++i) {
          uint8_t clear = uint8_t(p[i] & ~src[i]);  // bits this program would clear
          uint8_t done = 0;
          for (unsigned b = 0; b < 8; ++b)
            if ((clear >> b) & 1u && half(self->rng_)) done = uint8_t(done | (1u << b));
          p[i] = uint8_t(p[i] & ~done);
        }
        return SC_ERR_FLASH;
      }
      for (uint32_t i = 0; i < u; ++i) p[i] = uint8_t(p[i] & src[i]);
    }
    return SC_OK;
  }

  uint32_t sector_size_, sector_count_, prog_unit_;
  std::vector<uint8_t> mem_;
  std::vector<uint32_t> erases_;
  std::mt19937 rng_;
  bool cut_armed_ = false, dead_ = false, torn_ = false;
  uint64_t cut_left_ = 0, ops_ = 0, violations_ = 0, reprograms_ = 0;
  uint32_t wear_limit_ = 0;
};

}  // namespace sc_test
