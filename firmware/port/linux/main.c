/* strapcal-device — the firmware core (sc/device.h) as a Linux program: the device simulator.
 *
 * It replays a session CSV as its sensor (real time, or --speed times faster, looping at the
 * end), compensates every sample with the active parameters, streams the samples as CAN
 * frames, keeps its flash in a file with the NOR rules of the MCU, and serves the parameter
 * protocol on the simulator bus (--bus sim:PATH, the default) and/or a SocketCAN interface
 * (--can IFACE). Usage: strapcal-device --help. The bus framing: sc/simbus.h and
 * docs/protocol.md.
 */
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <time.h>
#include <unistd.h>

#include "linux_can.h"
#include "linux_flash.h"
#include "linux_replay.h"
#include "linux_simbus.h"
#include "sc/device.h"
#include "sc/sha256.h"
#include "sc/simbus.h"
#include "sc/store.h"

static volatile sig_atomic_t sc_stop_flag = 0;

static void sc_on_signal(int sig) {
  (void)sig;
  sc_stop_flag = 1;
}

typedef struct {
  struct timespec t0;
  sc_simbus_t *bus;
  sc_linux_can_t *can;
  sc_device_t *dev;
  uint8_t i2c_addr;
  uint32_t can_errors;
} sc_app_t;

static double sc_mono_s(const struct timespec *t0) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)(t.tv_sec - t0->tv_sec) + (double)(t.tv_nsec - t0->tv_nsec) * 1e-9;
}

static uint32_t sc_port_now_ms(void *ctx) {
  const sc_app_t *a = (const sc_app_t *)ctx;
  return (uint32_t)(uint64_t)(sc_mono_s(&a->t0) * 1000.0);
}

static sc_status_t sc_port_entropy(void *ctx, uint8_t *buf, uint32_t len) {
  (void)ctx;
  uint32_t done = 0;
  while (done < len) {
    const ssize_t n = getrandom(buf + done, len - done, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return SC_ERR_STATE;
    done += (uint32_t)n;
  }
  return SC_OK;
}

static sc_status_t sc_port_can_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc) {
  sc_app_t *a = (sc_app_t *)ctx;
  sc_status_t st = SC_OK;
  /* 29-bit frames (the DroneCAN node) go to SocketCAN only: the simulator bus is 11-bit. */
  if (a->bus != NULL && (id & SC_CAN_ID_EXT) == 0u) sc_simbus_send_can(a->bus, id, data, dlc);
  if (a->can != NULL) {
    const int r = sc_linux_can_send(a->can, id, data, dlc);
    if (r == 1) st = SC_ERR_BUSY;
    if (r < 0) {
      a->can_errors++;
      st = SC_ERR_STATE;
    }
  }
  return st;
}

static void sc_on_can(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc) {
  sc_app_t *a = (sc_app_t *)ctx;
  sc_device_can_rx(a->dev, id, data, dlc);
}

static uint8_t sc_on_i2c(void *ctx, uint8_t addr, const uint8_t *wdata, uint8_t wlen,
                         uint8_t *rdata, uint8_t rlen) {
  sc_app_t *a = (sc_app_t *)ctx;
  if (addr != a->i2c_addr) return (uint8_t)SC_SIMBUS_I2C_NACK_ADDR;
  if (wlen > 0 && sc_device_i2c_write(a->dev, wdata, wlen) != SC_OK)
    return (uint8_t)SC_SIMBUS_I2C_NACK_DATA;
  if (rlen > 0 && sc_device_i2c_read(a->dev, rdata, rlen) != rlen)
    return (uint8_t)SC_SIMBUS_I2C_NACK_DATA;
  return (uint8_t)SC_SIMBUS_I2C_ACK;
}

static void sc_usage(FILE *out) {
  fprintf(out,
          "usage: strapcal-device --secret-file KEY --flash FILE [options]\n"
          "  --session FILE.csv    replay this raw session CSV as the sensor (loops at the end);\n"
          "                        without it the sensor outputs zero counts at 25 degC\n"
          "  --speed X             replay X times faster than real time (default 1)\n"
          "  --rate HZ             sample rate without --session (default 200)\n"
          "  --flash FILE          the flash, persisted (created erased if missing)\n"
          "  --flash-sector-size N bytes per sector (default 4096; %u sectors)\n"
          "  --secret-file FILE    device secret: 16 bytes as 32 hex characters\n"
          "  --bus sim:PATH        simulator bus socket (default, when --can is not given:\n"
          "                        sim:/tmp/strapcal-sim.sock)\n"
          "  --can IFACE           serve on a SocketCAN interface (CAN_RAW, own ISO-TP)\n"
          "  --request-id ID       tester -> device identifier (default 0x7E0)\n"
          "  --response-id ID      device -> tester identifier (default 0x7E8)\n"
          "  --stream-id ID        first of the 4 stream identifiers (default 0x180)\n"
          "  --stream MODE         off | raw | compensated | both (default both)\n"
          "  --i2c-addr ADDR       I2C target address on the simulator bus (default 0x68)\n"
          "  --dronecan NODE       also be a DroneCAN node on --can (29-bit frames beside UDS);\n"
          "                        NODE 1..125, or 0 for dynamic node id allocation (the\n"
          "                        default until a saved uavcan.node_id overrides it)\n"
          "  --rawimu-rate HZ      DroneCAN RawIMU rate until a saved one (default 50; 0 off)\n"
          "  --acc-noise UG        accelerometer white noise, ug/sqrt(Hz) (default 70)\n"
          "  --acc-bi UG           accelerometer bias instability, ug (default 20)\n"
          "  --gyr-noise DPS       gyro white noise, deg/s/sqrt(Hz) (default 0.004)\n"
          "  --gyr-bi DPH          gyro bias instability, deg/h (default 3)\n"
          "                        (the noise model of the in-field routines' gates; the\n"
          "                        defaults are those of `strapcal simulate`)\n"
          "  --quiet               no start/stop messages\n",
          SC_STORE_SECTORS);
}

static int sc_parse_u32(const char *opt, const char *s, uint32_t max, uint32_t *out) {
  char *end = NULL;
  errno = 0;
  const unsigned long v = strtoul(s, &end, 0);
  if (s[0] == '\0' || *end != '\0' || errno != 0 || v > max) {
    fprintf(stderr, "strapcal-device: %s: bad value '%s' (0..%u)\n", opt, s, max);
    return 1;
  }
  *out = (uint32_t)v;
  return 0;
}

static int sc_load_secret(const char *path, uint8_t secret[SC_UDS_SECRET_LEN]) {
  FILE *f = fopen(path, "r");
  if (f == NULL) {
    fprintf(stderr, "strapcal-device: cannot open secret file %s: %s\n", path, strerror(errno));
    return 1;
  }
  char buf[128];
  const size_t n = fread(buf, 1, sizeof buf - 1, f);
  fclose(f);
  buf[n] = '\0';
  size_t len = n;
  while (len > 0 && (buf[len - 1] == '\n' || buf[len - 1] == '\r' || buf[len - 1] == ' '))
    buf[--len] = '\0';
  if (len != 2 * SC_UDS_SECRET_LEN) {
    fprintf(stderr,
            "strapcal-device: %s: the device secret must be %u bytes as %u hex characters\n", path,
            SC_UDS_SECRET_LEN, 2 * SC_UDS_SECRET_LEN);
    return 1;
  }
  for (unsigned i = 0; i < SC_UDS_SECRET_LEN; ++i) {
    unsigned v = 0;
    for (unsigned k = 0; k < 2; ++k) {
      const char c = buf[2 * i + k];
      unsigned nib;
      if (c >= '0' && c <= '9')
        nib = (unsigned)(c - '0');
      else if (c >= 'a' && c <= 'f')
        nib = (unsigned)(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F')
        nib = (unsigned)(c - 'A' + 10);
      else {
        fprintf(stderr, "strapcal-device: %s: not a hex character: '%c'\n", path, c);
        return 1;
      }
      v = v * 16u + nib;
    }
    secret[i] = (uint8_t)v;
  }
  return 0;
}

/* What the command line sets besides the device configuration. */
typedef struct {
  const char *session, *flash_path, *secret_path, *bus_path, *can_iface;
  double speed;
  uint32_t rate, sector_size, i2c_addr;
  int quiet;
  /* Noise model of the routines' gates: the default MEMS part of `strapcal simulate`. */
  double acc_noise_ug, acc_bi_ug, gyr_noise_dps, gyr_bi_dph;
} sc_args_t;

/* A positive number of at most 1e4 (the noise options); 2 (after the message) when it is not. */
static int sc_parse_noise(const char *o, const char *v, double *out) {
  char *end = NULL;
  const double x = strtod(v, &end);
  if (*end != '\0' || !(x > 0.0) || x > 1e4) {
    fprintf(stderr, "strapcal-device: %s: bad value '%s' (positive)\n", o, v);
    return 2;
  }
  *out = x;
  return 0;
}

/* One option o with its value v: 0, or the exit status 2 after the message. */
static int sc_parse_option(const char *o, const char *v, sc_args_t *a, sc_device_config_t *cfg) {
  uint32_t u = 0;
  if (strcmp(o, "--session") == 0)
    a->session = v;
  else if (strcmp(o, "--flash") == 0)
    a->flash_path = v;
  else if (strcmp(o, "--secret-file") == 0)
    a->secret_path = v;
  else if (strcmp(o, "--can") == 0)
    a->can_iface = v;
  else if (strcmp(o, "--dronecan") == 0) {
    if (sc_parse_u32(o, v, 125, &u)) return 2;
    cfg->dcan_enable = 1;
    cfg->dcan_node_id = (uint8_t)u;
  } else if (strcmp(o, "--rawimu-rate") == 0) {
    if (sc_parse_u32(o, v, 8000, &u)) return 2;
    cfg->dcan_rawimu_hz = (uint16_t)u;
  } else if (strcmp(o, "--bus") == 0) {
    if (strncmp(v, "sim:", 4) != 0 || v[4] == '\0') {
      fprintf(stderr, "strapcal-device: --bus expects sim:PATH, got '%s'\n", v);
      return 2;
    }
    a->bus_path = v + 4;
  } else if (strcmp(o, "--speed") == 0) {
    char *end = NULL;
    a->speed = strtod(v, &end);
    if (*end != '\0' || !(a->speed > 0.0) || a->speed > 1000.0) {
      fprintf(stderr, "strapcal-device: --speed: bad value '%s' (0 < X <= 1000)\n", v);
      return 2;
    }
  } else if (strcmp(o, "--rate") == 0) {
    if (sc_parse_u32(o, v, 8000, &a->rate) || a->rate == 0) return 2;
  } else if (strcmp(o, "--flash-sector-size") == 0) {
    if (sc_parse_u32(o, v, 1u << 20, &a->sector_size)) return 2;
  } else if (strcmp(o, "--request-id") == 0) {
    if (sc_parse_u32(o, v, 0x7FF, &u)) return 2;
    cfg->can_request_id = u;
  } else if (strcmp(o, "--response-id") == 0) {
    if (sc_parse_u32(o, v, 0x7FF, &u)) return 2;
    cfg->can_response_id = u;
  } else if (strcmp(o, "--stream-id") == 0) {
    if (sc_parse_u32(o, v, 0x7FF - 3, &u)) return 2;
    cfg->stream_base_id = u;
  } else if (strcmp(o, "--i2c-addr") == 0) {
    if (sc_parse_u32(o, v, 0x77, &a->i2c_addr) || a->i2c_addr < 0x08) {
      fprintf(stderr, "strapcal-device: --i2c-addr: use 0x08..0x77\n");
      return 2;
    }
  } else if (strcmp(o, "--acc-noise") == 0) {
    return sc_parse_noise(o, v, &a->acc_noise_ug);
  } else if (strcmp(o, "--acc-bi") == 0) {
    return sc_parse_noise(o, v, &a->acc_bi_ug);
  } else if (strcmp(o, "--gyr-noise") == 0) {
    return sc_parse_noise(o, v, &a->gyr_noise_dps);
  } else if (strcmp(o, "--gyr-bi") == 0) {
    return sc_parse_noise(o, v, &a->gyr_bi_dph);
  } else if (strcmp(o, "--stream") == 0) {
    if (strcmp(v, "off") == 0)
      cfg->stream_mode = SC_STREAM_OFF;
    else if (strcmp(v, "raw") == 0)
      cfg->stream_mode = SC_STREAM_RAW;
    else if (strcmp(v, "compensated") == 0)
      cfg->stream_mode = SC_STREAM_COMP;
    else if (strcmp(v, "both") == 0)
      cfg->stream_mode = SC_STREAM_BOTH;
    else {
      fprintf(stderr, "strapcal-device: --stream: off, raw, compensated or both\n");
      return 2;
    }
  } else {
    fprintf(stderr, "strapcal-device: unknown option %s (--help)\n", o);
    return 2;
  }
  return 0;
}

/* The command line into a and cfg (the secret loaded): -1 to run, else the exit status. */
static int sc_parse_args(int argc, char **argv, sc_args_t *a, sc_device_config_t *cfg) {
  for (int i = 1; i < argc; ++i) {
    const char *o = argv[i];
    if (strcmp(o, "--help") == 0 || strcmp(o, "-h") == 0) {
      sc_usage(stdout);
      return 0;
    }
    if (strcmp(o, "--quiet") == 0) {
      a->quiet = 1;
      continue;
    }
    if (i + 1 >= argc) {
      fprintf(stderr, "strapcal-device: %s needs a value (--help)\n", o);
      return 2;
    }
    const char *v = argv[++i];
    if (sc_parse_option(o, v, a, cfg)) return 2;
  }
  if (a->secret_path == NULL || a->flash_path == NULL) {
    fprintf(stderr, "strapcal-device: --secret-file and --flash are required (--help)\n");
    return 2;
  }
  if (a->bus_path == NULL && a->can_iface == NULL) a->bus_path = "/tmp/strapcal-sim.sock";
  if (cfg->can_request_id == cfg->can_response_id) {
    fprintf(stderr, "strapcal-device: request and response identifiers must differ\n");
    return 2;
  }
  if (sc_load_secret(a->secret_path, cfg->secret)) return 2;
  if (cfg->dcan_enable && a->can_iface == NULL) {
    fprintf(stderr, "strapcal-device: --dronecan needs --can IFACE\n");
    return 2;
  }
  return -1;
}

/* The hardware unique id of this simulated unit: derived from its secret, so that one device
 * keeps its id across runs and two devices with different secrets differ. */
static void sc_derive_unique_id(sc_device_config_t *cfg) {
  static const uint8_t tag[7] = {'s', 'c', '-', 'u', 'i', 'd', ':'};
  uint8_t msg[sizeof tag + SC_UDS_SECRET_LEN], dig[SC_SHA256_DIGEST_LEN];
  memcpy(msg, tag, sizeof tag);
  memcpy(msg + 7, cfg->secret, SC_UDS_SECRET_LEN);
  sc_sha256(msg, sizeof msg, dig);
  memcpy(cfg->unique_id, dig, sizeof cfg->unique_id);
}

/* The noise model of the routines' gates in the device's fixed-point formats. */
static void sc_set_noise_gates(const sc_args_t *a, sc_device_config_t *cfg) {
  const double g = 9.80665, deg = 3.14159265358979323846 / 180.0;
  cfg->acc_density_mps2 = (sc_q10_22_t)lround(a->acc_noise_ug * 1e-6 * g * 4194304.0);
  cfg->acc_bias_instability_mps2 = (sc_q10_22_t)lround(a->acc_bi_ug * 1e-6 * g * 4194304.0);
  cfg->gyr_density_rad_s = (sc_q8_24_t)lround(a->gyr_noise_dps * deg * 16777216.0);
  cfg->gyr_bias_instability_rad_s = (sc_q8_24_t)lround(a->gyr_bi_dph / 3600.0 * deg * 16777216.0);
}

/* The sample clock: sample i of loop L is due at ((t_i - t_0) + L * (span + period)) / speed. */
typedef struct {
  const sc_replay_t *rp; /* NULL: the static sensor */
  double period, span, speed, start_s;
  size_t idx;
  uint64_t loops;
} sc_clock_t;

static double sc_due_s(const sc_clock_t *c) {
  return c->start_s + ((c->rp ? c->rp->t_s[c->idx] - c->rp->t_s[0] : (double)c->idx * c->period) +
                       (double)c->loops * (c->span + c->period)) /
                          c->speed;
}

/* Deliver every sample that is due; a sensor does not wait for a late reader, but a stall
 * longer than 0.5 s (debugger, suspended VM) restarts the clock instead of bursting. */
static void sc_deliver_due(sc_clock_t *c, sc_device_t *dev, double now) {
  int burst = 0;
  while (!sc_stop_flag && now >= c->start_s) {
    const double t_due = sc_due_s(c);
    if (t_due > now) break;
    if (now - t_due > 0.5) {
      c->start_s += now - t_due;
      break;
    }
    sc_raw_sample_t zero;
    memset(&zero, 0, sizeof zero);
    zero.temp_degc = 25 << 16;
    sc_device_sample(dev, c->rp ? &c->rp->raw[c->idx] : &zero);
    if (++c->idx == (c->rp ? c->rp->count : (size_t)1 << 40)) {
      c->idx = 0;
      ++c->loops;
    }
    if (++burst > 64) break;
  }
}

/* Serve the buses and feed the samples until a signal (0) or a CAN failure (1). */
static int sc_run(sc_app_t *app, sc_device_t *dev, sc_linux_can_t *can, sc_clock_t *c) {
  while (!sc_stop_flag) {
    const double due = sc_due_s(c);
    double now = sc_mono_s(&app->t0);
    int wait_ms = (int)ceil((due - now) * 1000.0);
    if (wait_ms > 1) wait_ms = 1;
    if (wait_ms < 0) wait_ms = 0;
    if (app->bus != NULL) {
      if (sc_simbus_poll(app->bus, wait_ms) < 0) continue; /* signal: re-check the flag */
    } else {
      struct pollfd p = {can->fd, POLLIN, 0};
      (void)poll(&p, 1, wait_ms);
    }
    if (app->can != NULL) {
      uint32_t id;
      uint8_t data[8], dlc;
      int r;
      while ((r = sc_linux_can_recv(can, &id, data, &dlc)) == 1)
        sc_device_can_rx(dev, id, data, dlc);
      if (r < 0) return 1;
    }
    sc_device_poll(dev);
    now = sc_mono_s(&app->t0);
    sc_deliver_due(c, dev, now);
  }
  return 0;
}

static void sc_print_stats(const sc_app_t *app, const sc_device_t *dev,
                           const sc_device_config_t *cfg, const sc_linux_flash_t *flash) {
  const sc_device_stats_t *s = sc_device_stats(dev);
  fprintf(stderr,
          "strapcal-device: stopped after %u samples, %u stream frames (%u missed by full "
          "clients), %u resets; flash: %u erases, %u programs\n",
          s->samples, s->stream_frames, app->bus ? app->bus->frames_missed : 0u, s->resets,
          flash->erase_count, flash->program_count);
  if (cfg->dcan_enable) {
    const sc_dcan_stats_t *ds = sc_dcan_node_stats(&dev->dcan);
    fprintf(stderr,
            "strapcal-device: DroneCAN since the last reset: %u RawIMU published, %u frames "
            "sent, %u transfers refused by a full queue, %u frames the port refused\n",
            ds->rawimu_published, ds->frames_tx, ds->tx_queue_full, ds->tx_errors);
  }
}

int main(int argc, char **argv) {
  sc_args_t a;
  memset(&a, 0, sizeof a);
  a.speed = 1.0;
  a.rate = 200;
  a.sector_size = 4096;
  a.i2c_addr = SC_I2C_ADDR_DEFAULT;
  a.acc_noise_ug = 70.0;
  a.acc_bi_ug = 20.0;
  a.gyr_noise_dps = 0.004;
  a.gyr_bi_dph = 3.0;
  sc_device_config_t cfg;
  sc_device_config_default(&cfg);
  cfg.stream_mode = SC_STREAM_BOTH;
  const int parsed = sc_parse_args(argc, argv, &a, &cfg);
  if (parsed >= 0) return parsed;
  sc_derive_unique_id(&cfg);

  sc_replay_t rp;
  memset(&rp, 0, sizeof rp);
  const char *session = a.session;
  uint32_t rate = a.rate;
  if (session != NULL) {
    if (sc_replay_load(&rp, session)) return 1;
    const double hz = 1.0 / rp.period_s;
    rate = (uint32_t)lround(hz);
    if (rate < 1 || rate > 8000) {
      fprintf(stderr, "strapcal-device: %s: sample rate %.1f Hz outside 1..8000\n", session, hz);
      return 1;
    }
  }
  cfg.sample_rate_hz = rate;
  sc_set_noise_gates(&a, &cfg);

  static sc_app_t app;
  static sc_device_t dev;
  static sc_simbus_t bus;
  static sc_linux_can_t can;
  static sc_linux_flash_t flash;
  sc_port_t port;
  memset(&port, 0, sizeof port);
  clock_gettime(CLOCK_MONOTONIC, &app.t0);
  app.dev = &dev;
  app.i2c_addr = (uint8_t)a.i2c_addr;
  if (sc_linux_flash_open(&flash, a.flash_path, a.sector_size, SC_STORE_SECTORS, 8, &port.flash))
    return 1;
  port.now_ms = sc_port_now_ms;
  port.entropy = sc_port_entropy;
  port.can_send = sc_port_can_send;
  port.ctx = &app;

  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = sc_on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  signal(SIGPIPE, SIG_IGN);

  /* The buses come up before the device boots; the device sends nothing before the first
   * request or sample, so nothing is lost. */
  const char *bus_path = a.bus_path, *can_iface = a.can_iface;
  if (bus_path != NULL) {
    const sc_simbus_handlers_t h = {sc_on_can, sc_on_i2c, &app};
    if (sc_simbus_open(&bus, bus_path, &h)) return 1;
    app.bus = &bus;
  }
  if (can_iface != NULL) {
    if (sc_linux_can_open(&can, can_iface, cfg.can_request_id, cfg.dcan_enable)) {
      if (app.bus != NULL) sc_simbus_close(&bus);
      return 1;
    }
    app.can = &can;
  }
  const sc_status_t st = sc_device_init(&dev, &port, &cfg);
  if (st != SC_OK) {
    fprintf(stderr, "strapcal-device: device init failed: %s\n", sc_status_str(st));
    return 1;
  }
  if (!a.quiet) {
    fprintf(stderr,
            "strapcal-device: %s%s%s%s%s, %u Hz%s, request 0x%03X response 0x%03X stream "
            "0x%03X, i2c 0x%02X, flash %s\n",
            bus_path ? "sim:" : "", bus_path ? bus_path : "", bus_path && can_iface ? " + " : "",
            can_iface ? "can:" : "", can_iface ? can_iface : "", rate,
            session ? " replaying a session" : " (static sensor)", cfg.can_request_id,
            cfg.can_response_id, cfg.stream_base_id, a.i2c_addr, a.flash_path);
  }

  sc_clock_t clk;
  memset(&clk, 0, sizeof clk);
  clk.rp = session ? &rp : NULL;
  clk.period = session ? rp.period_s : 1.0 / rate;
  clk.span = session ? rp.t_s[rp.count - 1] - rp.t_s[0] : 0.0;
  clk.speed = a.speed;
  clk.start_s = sc_mono_s(&app.t0);
  const int rc = sc_run(&app, &dev, &can, &clk);
  if (!a.quiet) sc_print_stats(&app, &dev, &cfg, &flash);
  if (app.bus != NULL) sc_simbus_close(&bus);
  if (app.can != NULL) sc_linux_can_close(&can);
  sc_linux_flash_close(&flash);
  sc_replay_free(&rp);
  return rc;
}
