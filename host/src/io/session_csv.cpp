// strapcal host — session CSV and imu_tk readers/writers. Format and rules in session_csv.hpp
// and docs/formats.md.
#include "io/session_csv.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "io/error.hpp"
#include "io/files.hpp"

namespace sc {

const char *unit_suffix(AccUnit u) {
  switch (u) {
    case AccUnit::Lsb: return "lsb";
    case AccUnit::Mps2: return "mps2";
    case AccUnit::G: return "g";
  }
  return "?";
}

const char *unit_suffix(GyrUnit u) {
  switch (u) {
    case GyrUnit::Lsb: return "lsb";
    case GyrUnit::RadS: return "rad_s";
    case GyrUnit::Dps: return "dps";
  }
  return "?";
}

double acc_unit_to_mps2(AccUnit u) {
  switch (u) {
    case AccUnit::Mps2: return 1.0;
    case AccUnit::G: return kStandardGravity;
    case AccUnit::Lsb: break;
  }
  throw Error("accelerometer counts (lsb) have no physical unit factor: apply the lsb weight");
}

double gyr_unit_to_rad_s(GyrUnit u) {
  switch (u) {
    case GyrUnit::RadS: return 1.0;
    case GyrUnit::Dps: return 3.14159265358979323846 / 180.0;
    case GyrUnit::Lsb: break;
  }
  throw Error("gyro counts (lsb) have no physical unit factor: apply the lsb weight");
}

namespace {

// ---- low-level scanning -------------------------------------------------------------------------

inline bool is_blank(char c) { return c == ' ' || c == '\t'; }

// One line of the buffer: [b, e) without the line end ("\n" or "\r\n").
struct Line {
  const char *b;
  const char *e;
};

class LineReader {
 public:
  LineReader(const char *data, std::size_t size) : p_(data), end_(data + size) {}
  // Next line; false at the end. lineno() is the 1-based number of the line returned.
  bool next(Line &l) {
    if (p_ >= end_) return false;
    const char *nl = static_cast<const char *>(std::memchr(p_, '\n', std::size_t(end_ - p_)));
    const char *e = nl ? nl : end_;
    l.b = p_;
    l.e = e;
    if (l.e > l.b && l.e[-1] == '\r') --l.e;
    p_ = nl ? nl + 1 : end_;
    ++lineno_;
    return true;
  }
  std::size_t lineno() const { return lineno_; }

 private:
  const char *p_;
  const char *end_;
  std::size_t lineno_ = 0;
};

inline bool is_empty_line(const Line &l) {
  for (const char *c = l.b; c < l.e; ++c)
    if (!is_blank(*c)) return false;
  return true;
}
inline bool is_comment(const Line &l) {
  const char *c = l.b;
  while (c < l.e && is_blank(*c)) ++c;
  return c < l.e && *c == '#';
}

[[noreturn]] void fail(const std::string &name, std::size_t line, const std::string &what) {
  throw Error(name + ":" + std::to_string(line) + ": " + what);
}

// Numbers in messages: 9 significant digits (enough to tell neighbouring timestamps apart at
// 1 MHz over a day, short enough to read).
std::string fmt_num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Parses one number starting at p (after leading blanks), ending at a separator or the line end.
// Integers of up to 15 digits (raw counts) take a fast exact path; everything else goes through
// std::from_chars (correctly rounded). Returns the position after the number, or nullptr with
// `why` set.
const char *parse_number(const char *p, const char *e, double &out, const char *&why) {
  while (p < e && is_blank(*p)) ++p;
  if (p == e || *p == ',') {
    why = "empty field";
    return nullptr;
  }
  const char *s = p;
  bool neg = false;
  if (*s == '-' || *s == '+') {
    neg = *s == '-';
    ++s;
  }
  // Fast path: [-+]digits followed by a separator, a blank or the line end.
  {
    const char *d = s;
    std::int64_t v = 0;
    while (d < e && d - s < 16 && *d >= '0' && *d <= '9') v = v * 10 + (*d++ - '0');
    if (d > s && d - s < 16 && (d == e || *d == ',' || is_blank(*d))) {
      out = neg ? -static_cast<double>(v) : static_cast<double>(v);
      return d;
    }
  }
  // std::from_chars does not accept a leading '+'.
  const char *q = (*p == '+') ? p + 1 : p;
  if (q < e && *p == '+' && *q == '-') {
    why = "not a number";
    return nullptr;
  }
  const auto r = std::from_chars(q, e, out);
  if (r.ec == std::errc::result_out_of_range) {
    why = "number out of range";
    return nullptr;
  }
  if (r.ec != std::errc() || r.ptr == q) {
    why = "not a number";
    return nullptr;
  }
  if (!std::isfinite(out)) {
    why = "NaN or infinity";
    return nullptr;
  }
  const char *t = r.ptr;
  if (t < e && *t != ',' && !is_blank(*t)) {
    why = "not a number";
    return nullptr;
  }
  return t;
}

// Median of positive steps (copy; nth_element).
double median_step(const std::vector<double> &t) {
  std::vector<double> d;
  d.reserve(t.size() > 0 ? t.size() - 1 : 0);
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  if (d.empty()) return 0.0;
  const std::size_t mid = d.size() / 2;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(mid), d.end());
  return d[mid];
}

// Maps a sample index back to its line: data rows are consecutive except where comment or blank
// lines were skipped; `skips` holds (index of the next sample, lines skipped) at each skip.
struct LineMap {
  std::size_t first_data_line = 0;
  std::vector<std::pair<std::size_t, std::size_t>> skips;  // cumulative skipped lines
  std::size_t skipped = 0;
  void skip(std::size_t next_index) {
    ++skipped;
    if (!skips.empty() && skips.back().first == next_index)
      skips.back().second = skipped;
    else
      skips.emplace_back(next_index, skipped);
  }
  std::size_t line_of(std::size_t index) const {
    // number of lines skipped before sample `index`: last entry with first <= index
    auto it = std::upper_bound(skips.begin(), skips.end(), std::make_pair(index, SIZE_MAX));
    const std::size_t sk = (it == skips.begin()) ? 0 : std::prev(it)->second;
    return first_data_line + index + sk;
  }
};

// ---- session CSV --------------------------------------------------------------------------------

enum Slot { kT = 0, kAx, kAy, kAz, kGx, kGy, kGz, kTemp, kSlots };
const char *const kSlotBase[kSlots] = {"t_s",   "acc_x", "acc_y", "acc_z",
                                       "gyr_x", "gyr_y", "gyr_z", "temp_degc"};

bool parse_acc_unit(const std::string &u, AccUnit &out) {
  if (u == "lsb")
    out = AccUnit::Lsb;
  else if (u == "mps2")
    out = AccUnit::Mps2;
  else if (u == "g")
    out = AccUnit::G;
  else
    return false;
  return true;
}
bool parse_gyr_unit(const std::string &u, GyrUnit &out) {
  if (u == "lsb")
    out = GyrUnit::Lsb;
  else if (u == "rad_s")
    out = GyrUnit::RadS;
  else if (u == "dps")
    out = GyrUnit::Dps;
  else
    return false;
  return true;
}

std::string trim(const char *b, const char *e) {
  while (b < e && is_blank(*b)) ++b;
  while (e > b && is_blank(e[-1])) --e;
  return std::string(b, e);
}

}  // namespace

Session parse_session_csv(const char *data, std::size_t size, const std::string &name) {
  Session s;
  s.source = name;
  if (size == 0) fail(name, 1, "empty file");
  LineReader lr(data, size);
  Line l{};
  // Header: the first line that is neither a comment nor blank.
  bool have_header = false;
  while (lr.next(l)) {
    if (is_comment(l) || is_empty_line(l)) continue;
    have_header = true;
    break;
  }
  if (!have_header) fail(name, lr.lineno() == 0 ? 1 : lr.lineno(), "empty file (no header row)");
  const std::size_t header_line = lr.lineno();

  // Column order -> slot.
  std::vector<int> col_slot;
  int slot_col[kSlots];
  std::fill(std::begin(slot_col), std::end(slot_col), -1);
  bool acc_unit_set = false, gyr_unit_set = false;
  {
    const char *b = l.b;
    while (true) {
      const char *c = static_cast<const char *>(std::memchr(b, ',', std::size_t(l.e - b)));
      const char *fe = c ? c : l.e;
      const std::string col = trim(b, fe);
      const int index = static_cast<int>(col_slot.size());
      int slot = -1;
      if (col.empty())
        fail(name, header_line,
             "empty column name in the header (column " + std::to_string(index + 1) + ")");
      if (col == "t_s")
        slot = kT;
      else if (col == "temp_degc")
        slot = kTemp;
      else if (col.size() > 6 &&
               (col.compare(0, 4, "acc_") == 0 || col.compare(0, 4, "gyr_") == 0) &&
               col[4] >= 'x' && col[4] <= 'z' && col[5] == '_') {
        const bool acc = col[0] == 'a';
        const int axis = col[4] - 'x';
        const std::string unit = col.substr(6);
        if (acc) {
          AccUnit u;
          if (!parse_acc_unit(unit, u))
            fail(name, header_line,
                 "unknown unit \"" + unit + "\" in column \"" + col +
                     "\" (accelerometer units: lsb, mps2, g)");
          if (acc_unit_set && u != s.acc_unit)
            fail(name, header_line, "column \"" + col + "\": the accelerometer columns mix units");
          s.acc_unit = u;
          acc_unit_set = true;
          slot = kAx + axis;
        } else {
          GyrUnit u;
          if (!parse_gyr_unit(unit, u))
            fail(name, header_line,
                 "unknown unit \"" + unit + "\" in column \"" + col +
                     "\" (gyro units: lsb, rad_s, dps)");
          if (gyr_unit_set && u != s.gyr_unit)
            fail(name, header_line, "column \"" + col + "\": the gyro columns mix units");
          s.gyr_unit = u;
          gyr_unit_set = true;
          slot = kGx + axis;
        }
      } else {
        fail(name, header_line,
             "unknown column \"" + col +
                 "\" (expected t_s, acc_{x,y,z}_<unit>, gyr_{x,y,z}_<unit>, temp_degc)");
      }
      if (slot_col[slot] >= 0) fail(name, header_line, "repeated column \"" + col + "\"");
      slot_col[slot] = index;
      col_slot.push_back(slot);
      if (!c) break;
      b = c + 1;
    }
    for (int k = 0; k < kTemp; ++k)
      if (slot_col[k] < 0)
        fail(name, header_line,
             std::string("missing column ") + kSlotBase[k] + (k == kT ? "" : "_<unit>"));
  }
  s.has_temp = slot_col[kTemp] >= 0;
  const std::size_t ncols = col_slot.size();

  // Rows. Reserve by the number of line ends left (cheap memchr scan) to avoid regrowth.
  {
    const std::size_t nl = std::size_t(std::count(l.e, data + size, '\n'));
    s.samples.reserve(nl + 1);
  }
  LineMap map;
  map.first_data_line = header_line + 1;
  double prev_t = -std::numeric_limits<double>::infinity();
  double vals[kSlots];
  while (lr.next(l)) {
    if (is_comment(l) || is_empty_line(l)) {
      map.skip(s.samples.size());
      continue;
    }
    const std::size_t line = lr.lineno();
    const char *p = l.b;
    std::size_t col = 0;
    while (true) {
      if (col >= ncols)
        fail(name, line,
             "too many fields (expected " + std::to_string(ncols) + ", as in the header)");
      const char *why = nullptr;
      double v = 0;
      const char *q = parse_number(p, l.e, v, why);
      if (!q) {
        const int slot = col_slot[col];
        std::string colname = kSlotBase[slot];
        fail(name, line,
             std::string(why) + " in field " + std::to_string(col + 1) + " (" + colname + "): \"" +
                 trim(p, std::find(p, l.e, ',')) + "\"");
      }
      vals[col_slot[col]] = v;
      ++col;
      while (q < l.e && is_blank(*q)) ++q;
      if (q == l.e) break;
      // *q == ',' here (parse_number stops only at blanks, ',' or the end)
      if (*q != ',') fail(name, line, "unexpected character after a number");
      p = q + 1;
    }
    if (col != ncols)
      fail(name, line,
           "truncated row: " + std::to_string(col) + " of " + std::to_string(ncols) + " fields");
    const double t = vals[kT];
    if (t == prev_t) fail(name, line, "repeated timestamp t = " + fmt_num(t) + " s");
    if (t < prev_t)
      fail(name, line,
           "timestamps not sorted: t = " + fmt_num(t) + " s after " + fmt_num(prev_t) + " s");
    prev_t = t;
    Sample smp;
    smp.t_s = t;
    smp.acc[0] = vals[kAx];
    smp.acc[1] = vals[kAy];
    smp.acc[2] = vals[kAz];
    smp.gyr[0] = vals[kGx];
    smp.gyr[1] = vals[kGy];
    smp.gyr[2] = vals[kGz];
    smp.temp_degc = s.has_temp ? vals[kTemp] : std::numeric_limits<double>::quiet_NaN();
    s.samples.push_back(smp);
  }
  if (s.samples.empty()) fail(name, header_line + 1, "no data rows after the header");

  // Gaps: a step larger than kGapFactor x the median step.
  if (s.samples.size() >= 3) {
    std::vector<double> ts(s.samples.size());
    for (std::size_t i = 0; i < ts.size(); ++i) ts[i] = s.samples[i].t_s;
    const double med = median_step(ts);
    for (std::size_t i = 1; i < ts.size(); ++i) {
      const double dt = ts[i] - ts[i - 1];
      if (dt > kGapFactor * med)
        fail(name, map.line_of(i),
             "gap of " + fmt_num(dt) + " s before this row (more than " + fmt_num(kGapFactor) +
                 " x the median step of " + fmt_num(med) + " s)");
    }
  }
  return s;
}

namespace {

// The whole file in one buffer with fstat + read (read_file_bytes goes through an iostream
// iterator, byte by byte: a sixth of the time of a 140 MB session).
std::string slurp(const std::string &path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  std::string buf;
  if (::fstat(fd, &st) == 0 && st.st_size > 0) buf.reserve(std::size_t(st.st_size));
  char chunk[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw Error(path + ": read error: " + std::strerror(e));
    }
    if (n == 0) break;
    buf.append(chunk, std::size_t(n));
  }
  ::close(fd);
  return buf;
}

}  // namespace

Session read_session_csv(const std::string &path) {
  const std::string bytes = slurp(path);
  return parse_session_csv(bytes.data(), bytes.size(), path);
}

namespace {

void append_num(std::string &out, double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void check_writable(const Session &s, const std::string &what) {
  double prev = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    const Sample &x = s.samples[i];
    bool ok = std::isfinite(x.t_s);
    for (int k = 0; k < 3; ++k) ok = ok && std::isfinite(x.acc[k]) && std::isfinite(x.gyr[k]);
    if (s.has_temp) ok = ok && std::isfinite(x.temp_degc);
    if (!ok) throw Error(what + ": sample " + std::to_string(i) + " has a non-finite value");
    if (!(x.t_s > prev))
      throw Error(what + ": sample " + std::to_string(i) + ": time does not increase");
    prev = x.t_s;
  }
}

}  // namespace

std::string session_csv_text(const Session &s, const std::string &comment) {
  check_writable(s, s.source.empty() ? std::string("session") : s.source);
  std::string out;
  out.reserve(64 + s.samples.size() * 56);
  if (!comment.empty()) {
    std::size_t b = 0;
    while (b <= comment.size()) {
      std::size_t e = comment.find('\n', b);
      if (e == std::string::npos) e = comment.size();
      out += "# ";
      out.append(comment, b, e - b);
      out += '\n';
      b = e + 1;
    }
  }
  const std::string au = unit_suffix(s.acc_unit), gu = unit_suffix(s.gyr_unit);
  out += "t_s,acc_x_" + au + ",acc_y_" + au + ",acc_z_" + au + ",gyr_x_" + gu + ",gyr_y_" + gu +
         ",gyr_z_" + gu;
  if (s.has_temp) out += ",temp_degc";
  out += '\n';
  for (const Sample &x : s.samples) {
    append_num(out, x.t_s);
    for (int k = 0; k < 3; ++k) {
      out += ',';
      append_num(out, x.acc[k]);
    }
    for (int k = 0; k < 3; ++k) {
      out += ',';
      append_num(out, x.gyr[k]);
    }
    if (s.has_temp) {
      out += ',';
      append_num(out, x.temp_degc);
    }
    out += '\n';
  }
  return out;
}

void write_session_csv(const std::string &path, const Session &s, const std::string &comment) {
  const std::string text = session_csv_text(s, comment);
  write_file_atomic(path, text);
}

// ---- imu_tk
// ---------------------------------------------------------------------------------------

namespace {

struct TkFile {
  std::vector<double> t;
  std::vector<double> v;  // 3 per sample
  std::vector<std::uint32_t> line;
};

TkFile parse_tk(const char *data, std::size_t size, const std::string &name) {
  TkFile f;
  if (size == 0) fail(name, 1, "empty file");
  LineReader lr(data, size);
  Line l{};
  double prev_t = -std::numeric_limits<double>::infinity();
  while (lr.next(l)) {
    if (is_comment(l) || is_empty_line(l)) continue;
    const std::size_t line = lr.lineno();
    double vals[4];
    const char *p = l.b;
    int n = 0;
    while (true) {
      while (p < l.e && (is_blank(*p) || *p == ',')) ++p;
      if (p == l.e) break;
      if (n == 4) fail(name, line, "too many fields (expected 4: t x y z)");
      const char *why = nullptr;
      const char *q = parse_number(p, l.e, vals[n], why);
      if (!q)
        fail(name, line,
             std::string(why) + " in field " + std::to_string(n + 1) + ": \"" +
                 trim(p, std::find_if(p, l.e, [](char c) { return is_blank(c) || c == ','; })) +
                 "\"");
      ++n;
      p = q;
    }
    if (n != 4) fail(name, line, "truncated row: " + std::to_string(n) + " of 4 fields (t x y z)");
    if (vals[0] == prev_t) fail(name, line, "repeated timestamp t = " + fmt_num(vals[0]) + " s");
    if (vals[0] < prev_t)
      fail(name, line,
           "timestamps not sorted: t = " + fmt_num(vals[0]) + " s after " + fmt_num(prev_t) + " s");
    prev_t = vals[0];
    f.t.push_back(vals[0]);
    f.v.insert(f.v.end(), vals + 1, vals + 4);
    f.line.push_back(static_cast<std::uint32_t>(line));
  }
  if (f.t.empty()) fail(name, lr.lineno() == 0 ? 1 : lr.lineno(), "empty file (no data rows)");
  if (f.t.size() >= 3) {
    const double med = median_step(f.t);
    for (std::size_t i = 1; i < f.t.size(); ++i) {
      const double dt = f.t[i] - f.t[i - 1];
      if (dt > kGapFactor * med)
        fail(name, f.line[i],
             "gap of " + fmt_num(dt) + " s before this row (more than " + fmt_num(kGapFactor) +
                 " x the median step of " + fmt_num(med) + " s)");
    }
  }
  return f;
}

}  // namespace

Session parse_imutk(const char *acc, std::size_t acc_size, const std::string &acc_name,
                    const char *gyr, std::size_t gyr_size, const std::string &gyr_name) {
  const TkFile a = parse_tk(acc, acc_size, acc_name);
  const TkFile g = parse_tk(gyr, gyr_size, gyr_name);
  // Tolerance: half the accelerometer's median period (a single sample: exact match only).
  const double tol = a.t.size() >= 2 ? 0.5 * median_step(a.t) : 0.0;
  const double lo = std::max(a.t.front(), g.t.front()) - tol;
  const double hi = std::min(a.t.back(), g.t.back()) + tol;
  Session s;
  s.acc_unit = AccUnit::Lsb;
  s.gyr_unit = GyrUnit::Lsb;
  s.has_temp = false;
  s.source = acc_name + "," + gyr_name;
  s.samples.reserve(std::min(a.t.size(), g.t.size()));
  std::size_t i = 0, j = 0;
  while (i < a.t.size() && a.t[i] < lo) ++i;
  while (j < g.t.size() && g.t[j] < lo) ++j;
  while (i < a.t.size() && a.t[i] <= hi) {
    if (j >= g.t.size() || g.t[j] > hi) {
      fail(acc_name, a.line[i],
           "no gyro sample within " + fmt_num(tol) + " s of t = " + fmt_num(a.t[i]) + " s in " +
               gyr_name);
    }
    const double d = a.t[i] - g.t[j];
    if (std::fabs(d) <= tol) {
      Sample x;
      x.t_s = a.t[i];
      for (int k = 0; k < 3; ++k) {
        x.acc[k] = a.v[3 * i + std::size_t(k)];
        x.gyr[k] = g.v[3 * j + std::size_t(k)];
      }
      x.temp_degc = std::numeric_limits<double>::quiet_NaN();
      s.samples.push_back(x);
      ++i;
      ++j;
    } else if (d < 0) {
      fail(acc_name, a.line[i],
           "no gyro sample within " + fmt_num(tol) + " s of t = " + fmt_num(a.t[i]) + " s in " +
               gyr_name);
    } else {
      fail(gyr_name, g.line[j],
           "no accelerometer sample within " + fmt_num(tol) + " s of t = " + fmt_num(g.t[j]) +
               " s in " + acc_name);
    }
  }
  if (j < g.t.size() && g.t[j] <= hi)
    fail(gyr_name, g.line[j],
         "no accelerometer sample within " + fmt_num(tol) + " s of t = " + fmt_num(g.t[j]) +
             " s in " + acc_name);
  if (s.samples.empty())
    fail(acc_name, a.line.front(), "no sample matches a gyro sample of " + gyr_name + " in time");
  return s;
}

Session read_imutk(const std::string &acc_path, const std::string &gyr_path) {
  const std::string a = slurp(acc_path);
  const std::string g = slurp(gyr_path);
  return parse_imutk(a.data(), a.size(), acc_path, g.data(), g.size(), gyr_path);
}

void write_imutk(const std::string &acc_path, const std::string &gyr_path, const Session &s) {
  if (s.acc_unit != AccUnit::Lsb || s.gyr_unit != GyrUnit::Lsb)
    throw Error("imu_tk files hold raw counts: the session must be in lsb units");
  std::string ta, tg;
  ta.reserve(s.samples.size() * 32);
  tg.reserve(s.samples.size() * 32);
  double prev = -std::numeric_limits<double>::infinity();
  for (std::size_t n = 0; n < s.samples.size(); ++n) {
    const Sample &x = s.samples[n];
    bool ok = std::isfinite(x.t_s) && x.t_s > prev;
    for (int k = 0; k < 3; ++k) ok = ok && std::isfinite(x.acc[k]) && std::isfinite(x.gyr[k]);
    if (!ok)
      throw Error("session: sample " + std::to_string(n) +
                  " is not writable (non-finite or time not increasing)");
    prev = x.t_s;
    append_num(ta, x.t_s);
    append_num(tg, x.t_s);
    for (int k = 0; k < 3; ++k) {
      ta += ' ';
      append_num(ta, x.acc[k]);
      tg += ' ';
      append_num(tg, x.gyr[k]);
    }
    ta += '\n';
    tg += '\n';
  }
  write_file_atomic(acc_path, ta);
  write_file_atomic(gyr_path, tg);
}

}  // namespace sc
