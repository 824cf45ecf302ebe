// strapcal host — i2c:/dev/i2c-N@ADDR through i2c-dev (Documentation/i2c/dev-interface.rst).
//
// Only SMBus "I2C block" transfers (I2C_SMBUS_I2C_BLOCK_DATA, at most 32 data bytes) are used:
// they are what i2c-stub and most USB-I2C bridges support; I2C_RDWR and plain read()/write()
// are not (EOPNOTSUPP on i2c-stub). The adapter's functionality is checked once at open.
// Transfers can be logged with SC_I2C_TRACE=FILE (transport/i2c_trace.hpp, applied by
// open_i2c_bus).
#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "transport/link.hpp"

namespace sc::transport {

namespace {

class I2cDev final : public I2cBus {
 public:
  I2cDev(const std::string &dev, std::uint8_t addr) : dev_(dev), addr_(addr) {
    fd_ = ::open(dev.c_str(), O_RDWR | O_CLOEXEC);
    if (fd_ < 0) {
      const int e = errno;
      if (e == ENOENT)
        throw TransportError("no I2C bus " + dev +
                             ": 'modprobe i2c-dev', and check 'i2cdetect -l'");
      if (e == EACCES || e == EPERM)
        throw TransportError("no permission to open " + dev +
                             ": add yourself to the i2c group or run as root");
      throw TransportError("cannot open " + dev + ": " + std::strerror(e));
    }
    unsigned long funcs = 0;
    if (::ioctl(fd_, I2C_FUNCS, &funcs) != 0) {
      const int e = errno;
      ::close(fd_);
      throw TransportError(dev + " is not an i2c-dev node: " + std::strerror(e));
    }
    if (!(funcs & I2C_FUNC_SMBUS_READ_I2C_BLOCK) || !(funcs & I2C_FUNC_SMBUS_WRITE_I2C_BLOCK)) {
      ::close(fd_);
      throw TransportError(dev + ": the adapter cannot do SMBus I2C-block transfers");
    }
    if (::ioctl(fd_, I2C_SLAVE, static_cast<unsigned long>(addr)) != 0) {
      const int e = errno;
      ::close(fd_);
      if (e == EBUSY)
        throw TransportError(peer() + " is claimed by a kernel driver: unbind it first");
      throw TransportError("cannot address " + peer() + ": " + std::strerror(e));
    }
  }
  ~I2cDev() override { ::close(fd_); }

  void write_block(std::uint8_t reg, const std::uint8_t *data, std::size_t n) override {
    if (n > I2C_SMBUS_BLOCK_MAX) throw TransportError("I2C block write longer than 32 bytes");
    i2c_smbus_data d{};
    d.block[0] = static_cast<std::uint8_t>(n);
    if (n > 0) std::memcpy(d.block + 1, data, n);
    xfer(I2C_SMBUS_WRITE, reg, &d, "write");
  }

  void read_block(std::uint8_t reg, std::uint8_t *data, std::size_t n) override {
    if (n == 0 || n > I2C_SMBUS_BLOCK_MAX)
      throw TransportError("I2C block read of 0 or more than 32 bytes");
    i2c_smbus_data d{};
    d.block[0] = static_cast<std::uint8_t>(n);  // I2C_SMBUS_I2C_BLOCK_DATA: the length to read
    xfer(I2C_SMBUS_READ, reg, &d, "read");
    if (d.block[0] != n) throw TransportError("short I2C read from " + peer());
    std::memcpy(data, d.block + 1, n);
  }

  std::string peer() const override {
    char b[16];
    std::snprintf(b, sizeof b, "0x%02X", addr_);
    return std::string(b) + " on " + dev_;
  }

 private:
  void xfer(std::uint8_t rw, std::uint8_t reg, i2c_smbus_data *d, const char *what) {
    i2c_smbus_ioctl_data a{};
    a.read_write = rw;
    a.command = reg;
    a.size = I2C_SMBUS_I2C_BLOCK_DATA;
    a.data = d;
    for (int attempt = 0;; ++attempt) {
      if (::ioctl(fd_, I2C_SMBUS, &a) == 0) return;
      const int e = errno;
      if (e == EINTR) continue;
      if (e == EAGAIN && attempt < 3) continue;  // arbitration lost: retry
      char b[16];
      std::snprintf(b, sizeof b, "0x%02X", reg);
      if (e == ENXIO || e == EREMOTEIO || e == EIO)
        throw TransportError("no answer from " + peer() + " (I2C " + what + " of register " + b +
                             "): is the sensor powered and the address right?");
      if (e == ETIMEDOUT)
        throw TransportError("I2C timeout on " + dev_ + ": is SDA/SCL stuck (pull-ups)?");
      if (e == EOPNOTSUPP)
        throw TransportError(dev_ + ": the adapter refused an I2C-block transfer");
      throw TransportError("I2C " + std::string(what) + " of register " + b + " on " + peer() +
                           ": " + std::strerror(e));
    }
  }
  int fd_ = -1;
  std::string dev_;
  std::uint8_t addr_;
};

}  // namespace

std::unique_ptr<I2cBus> open_i2c_dev(const std::string &dev, std::uint8_t addr) {
  return std::make_unique<I2cDev>(dev, addr);
}

}  // namespace sc::transport
