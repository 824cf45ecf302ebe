#include "transport/i2c_trace.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace sc::transport {
namespace {

class TracedI2c final : public I2cBus {
 public:
  TracedI2c(std::unique_ptr<I2cBus> inner, const std::string &path)
      : inner_(std::move(inner)), f_(std::fopen(path.c_str(), "a")) {
    if (f_ == nullptr)
      throw TransportError("SC_I2C_TRACE " + path + ": cannot open: " + std::strerror(errno));
  }
  ~TracedI2c() override { std::fclose(f_); }
  TracedI2c(const TracedI2c &) = delete;
  TracedI2c &operator=(const TracedI2c &) = delete;

  void write_block(std::uint8_t reg, const std::uint8_t *data, std::size_t n) override {
    inner_->write_block(reg, data, n);
    line('W', reg, 0, data, n);
  }
  void read_block(std::uint8_t reg, std::uint8_t *data, std::size_t n) override {
    inner_->read_block(reg, data, n);
    line('R', reg, n, data, n);
  }
  std::string peer() const override { return inner_->peer(); }

 private:
  void line(char kind, std::uint8_t reg, std::size_t n, const std::uint8_t *data, std::size_t len) {
    std::fprintf(f_, "%c %02x", kind, reg);
    if (kind == 'R') std::fprintf(f_, " %zu", n);
    std::fputc(' ', f_);
    for (std::size_t i = 0; i < len; ++i) std::fprintf(f_, "%02x", data[i]);
    std::fputc('\n', f_);
    std::fflush(f_);
  }
  std::unique_ptr<I2cBus> inner_;
  std::FILE *f_;
};

}  // namespace

std::unique_ptr<I2cBus> wrap_i2c_trace(std::unique_ptr<I2cBus> bus, const std::string &path) {
  return std::make_unique<TracedI2c>(std::move(bus), path);
}

std::unique_ptr<I2cBus> maybe_trace_i2c(std::unique_ptr<I2cBus> bus) {
  const char *path = std::getenv("SC_I2C_TRACE");
  if (path == nullptr || *path == '\0') return bus;
  return wrap_i2c_trace(std::move(bus), path);
}

}  // namespace sc::transport
