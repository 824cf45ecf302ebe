// strapcal tests — start strapcal-device in the background on a private simulator bus, run the
// strapcal CLI against it, and stop it again. Used by the end-to-end protocol tests and the
// flash benchmark (tests/proto/stage.cmake passes the executables' paths).
#pragma once

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace sc::test {

inline std::string make_temp_dir(const std::string &tag) {
  std::string tmpl = "/tmp/sc_" + tag + "_XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (::mkdtemp(buf.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return buf.data();
}

inline void write_text(const std::string &path, const std::string &text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + path);
}

inline std::string read_text(const std::string &path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline std::vector<unsigned char> read_bytes(const std::string &path) {
  const std::string s = read_text(path);
  return std::vector<unsigned char>(s.begin(), s.end());
}

// Runs a shell command; returns its exit status, its combined output in *out.
inline int run(const std::string &cmd, std::string *out = nullptr) {
  static int counter = 0;
  const std::string log =
      "/tmp/sc_run_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".log";
  const int rc = std::system((cmd + " >" + log + " 2>&1").c_str());
  if (out) *out = read_text(log);
  ::unlink(log.c_str());
  if (rc == -1 || !WIFEXITED(rc)) return -1;
  return WEXITSTATUS(rc);
}

// One simulated device: strapcal-device with its own flash file and bus socket in dir.
class SimDevice {
 public:
  SimDevice(std::string exe, std::string dir) : exe_(std::move(exe)), dir_(std::move(dir)) {}
  ~SimDevice() { stop(); }
  SimDevice(const SimDevice &) = delete;
  SimDevice &operator=(const SimDevice &) = delete;

  std::string socket() const { return dir_ + "/bus.sock"; }
  std::string port() const { return "sim:" + socket(); }
  std::string flash() const { return dir_ + "/flash.bin"; }
  std::string key() const { return dir_ + "/key.hex"; }
  std::string log() const { return dir_ + "/device.log"; }

  // Starts the device; extra arguments e.g. {"--session", csv, "--speed", "4"}.
  void start(const std::vector<std::string> &extra = {}) {
    stop();
    if (::access(key().c_str(), R_OK) != 0) write_text(key(), kSecretHex + std::string("\n"));
    ::unlink(socket().c_str());
    std::vector<std::string> args = {exe_,    "--secret-file", key(),  "--flash",
                                     flash(), "--bus",         port(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const std::string l = log();
      std::FILE *f = std::freopen(l.c_str(), "a", stderr);
      (void)f;
      std::vector<char *> argv;
      for (auto &a : args) argv.push_back(const_cast<char *>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(exe_.c_str(), argv.data());
      std::_Exit(127);
    }
    // Ready when the socket exists.
    for (int i = 0; i < 500; ++i) {
      struct stat st;
      if (::stat(socket().c_str(), &st) == 0) return;
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("strapcal-device exited at start: " + read_text(log()));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    throw std::runtime_error("strapcal-device did not open its socket: " + read_text(log()));
  }

  // SIGTERM and wait; returns the exit status (0 = clean shutdown).
  int stop() {
    if (pid_ <= 0) return 0;
    ::kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 300; ++i) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return -1;
  }

  static constexpr const char *kSecretHex = "00112233445566778899aabbccddeeff";

 private:
  std::string exe_, dir_;
  pid_t pid_ = -1;
};

}  // namespace sc::test
