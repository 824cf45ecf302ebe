// strapcal host — session CSV and imu_tk readers/writers. Format and rules in session_csv.hpp
// and docs/formats.md.
#include "io/session_csv.hpp"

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
#include "io/session_table.hpp"
#include "io/text_scan.hpp"
#include "io/time_quality.hpp"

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
    case AccUnit::G: return kStandardGravity_mps2;
    case AccUnit::Lsb: break;
  }
  throw Error("accelerometer counts (lsb) have no physical unit factor: apply the lsb weight");
}

double gyr_unit_to_rad_s(GyrUnit u) {
  switch (u) {
    case GyrUnit::RadS: return 1.0;
    case GyrUnit::Dps: return kRadPerDeg;
    case GyrUnit::Lsb: break;
  }
  throw Error("gyro counts (lsb) have no physical unit factor: apply the lsb weight");
}

namespace {

using text::fail;
using text::fmt_num;
using text::is_blank;
using text::is_comment;
using text::is_empty_line;
using text::Line;
using text::LineReader;
using text::median_step;
using text::parse_number;
using text::quote;
using text::trim;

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

// kTable.. : the rate-table columns (io/session_table.hpp), optional, all four or none.
enum Slot { kT = 0, kAx, kAy, kAz, kGx, kGy, kGz, kTemp, kTable, kSlots = kTable + 4 };
const char *const kSlotBase[kSlots] = {
    "t_s",   "acc_x",     "acc_y",          "acc_z",        "gyr_x",        "gyr_y",
    "gyr_z", "temp_degc", "table_rate_dps", "table_axis_x", "table_axis_y", "table_axis_z"};

// "# t0_s = <number>": the recorder clock time of t_s = 0 (written by session_csv_text when
// Session::t0_s is not 0). Other comments are free text.
// "# <key> = <number>" comments; false when the line is not one.
bool number_comment(const Line &l, const char *key, double &out) {
  const char *c = l.b;
  while (c < l.e && (is_blank(*c) || *c == '#')) ++c;
  const std::size_t n = std::strlen(key);
  if (std::size_t(l.e - c) <= n || std::memcmp(c, key, n) != 0) return false;
  double v = 0;
  const char *why = nullptr;
  if (!text::parse_field(c + n, l.e, v, why)) return false;
  out = v;
  return true;
}

void t0_comment(const Line &l, double &t0_s) { number_comment(l, "t0_s =", t0_s); }

// "# device_id_acc = N", "# device_id_gyr = N" (Session::acc_device_id / gyr_device_id).
void device_id_comment(const Line &l, Session &s) {
  double v = 0;
  const bool a = number_comment(l, "device_id_acc =", v);
  if (!a && !number_comment(l, "device_id_gyr =", v)) return;
  if (!(v >= 0 && v <= 4294967295.0 && v == static_cast<double>(static_cast<std::uint32_t>(v))))
    return;
  (a ? s.acc_device_id : s.gyr_device_id) = static_cast<std::uint32_t>(v);
}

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

// The header row l (line header_line): each column's slot in file order (col_slot) and each
// slot's column (slot_col, -1 when absent); sets the session's units. Fails on an unknown,
// repeated or missing column.
struct Header {
  std::vector<int> col_slot;
  int slot_col[kSlots];
};

Header parse_header(const Line &l, Session &s, const std::string &name, std::size_t header_line) {
  Header hd;
  std::vector<int> &col_slot = hd.col_slot;
  int *slot_col = hd.slot_col;
  std::fill(std::begin(hd.slot_col), std::end(hd.slot_col), -1);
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
      else if (table_csv::column_index(col) >= 0)
        slot = kTable + table_csv::column_index(col);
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
                 "unknown unit " + quote(unit) + " in column " + quote(col) +
                     " (accelerometer units: lsb, mps2, g)");
          if (acc_unit_set && u != s.acc_unit)
            fail(name, header_line,
                 "column " + quote(col) + ": the accelerometer columns mix units");
          s.acc_unit = u;
          acc_unit_set = true;
          slot = kAx + axis;
        } else {
          GyrUnit u;
          if (!parse_gyr_unit(unit, u))
            fail(name, header_line,
                 "unknown unit " + quote(unit) + " in column " + quote(col) +
                     " (gyro units: lsb, rad_s, dps)");
          if (gyr_unit_set && u != s.gyr_unit)
            fail(name, header_line, "column " + quote(col) + ": the gyro columns mix units");
          s.gyr_unit = u;
          gyr_unit_set = true;
          slot = kGx + axis;
        }
      } else {
        fail(name, header_line,
             "unknown column " + quote(col) +
                 " (expected t_s, acc_{x,y,z}_<unit>, gyr_{x,y,z}_<unit>, temp_degc, "
                 "table_rate_dps, "
                 "table_axis_{x,y,z}; a file in "
                 "another layout: strapcal import --columns, docs/formats.md)");
      }
      if (slot_col[slot] >= 0) fail(name, header_line, "repeated column " + quote(col));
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
  return hd;
}

}  // namespace

Session parse_session_csv(const char *data, std::size_t size, const std::string &name,
                          double max_gap_s) {
  Session s;
  s.source = name;
  if (size == 0) fail(name, 1, "empty file");
  LineReader lr(data, size);
  Line l{};
  // Header: the first line that is neither a comment nor blank.
  bool have_header = false;
  while (lr.next(l)) {
    if (is_comment(l)) {
      t0_comment(l, s.t0_s);
      device_id_comment(l, s);
      table_csv::geometry_comment(l.b, l.e, s.table_geom, name, lr.lineno());
      continue;
    }
    if (is_empty_line(l)) continue;
    have_header = true;
    break;
  }
  if (!have_header) fail(name, lr.lineno() == 0 ? 1 : lr.lineno(), "empty file (no header row)");
  const std::size_t header_line = lr.lineno();

  const Header hd = parse_header(l, s, name, header_line);
  const std::vector<int> &col_slot = hd.col_slot;
  const int *slot_col = hd.slot_col;
  s.has_temp = slot_col[kTemp] >= 0;
  bool has_table = false;
  int table_field[table_csv::kColumns];
  for (int k = 0; k < table_csv::kColumns; ++k) {
    table_field[k] = slot_col[kTable + k] + 1;
    has_table = has_table || slot_col[kTable + k] >= 0;
  }
  if (has_table)
    for (int k = 0; k < table_csv::kColumns; ++k)
      if (slot_col[kTable + k] < 0)
        fail(name, header_line,
             std::string("missing column ") + table_csv::kColumnName[k] +
                 " (the rate-table columns come all four together)");
  const std::size_t ncols = col_slot.size();

  // Rows. Reserve by the rows the rest can hold (line ends, bounded by its size) to avoid
  // regrowth.
  s.samples.reserve(text::rows_upper_bound(l.e, data + size));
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
             std::string(why) + " in field " + std::to_string(col + 1) + " (" + colname +
                 "): " + quote(p, std::find(p, l.e, ',')));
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
    if (has_table) s.table.push_back(table_csv::row(vals + kTable, table_field, name, line));
  }
  if (s.samples.empty()) fail(name, header_line + 1, "no data rows after the header");

  // Gaps (time_quality.hpp): counted up to the limit, an error beyond it.
  std::size_t long_gap = SIZE_MAX;
  s.time = measure_time_quality(s, max_gap_s, &long_gap);
  if (long_gap != SIZE_MAX)
    fail(name, map.line_of(long_gap),
         long_gap_message(s.samples[long_gap].t_s - s.samples[long_gap - 1].t_s, s.time));
  return s;
}

Session read_session_csv(const std::string &path, double max_gap_s) {
  const std::string bytes = text::slurp(path);
  return parse_session_csv(bytes.data(), bytes.size(), path, max_gap_s);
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
  if (s.t0_s != 0) {
    out += "# t0_s = ";
    append_num(out, s.t0_s);
    out += '\n';
  }
  if (s.acc_device_id) out += "# device_id_acc = " + std::to_string(s.acc_device_id) + "\n";
  if (s.gyr_device_id) out += "# device_id_gyr = " + std::to_string(s.gyr_device_id) + "\n";
  const bool table = !s.table.empty();
  if (table && s.table.size() != s.samples.size())
    throw Error("session: " + std::to_string(s.table.size()) + " table rows for " +
                std::to_string(s.samples.size()) + " samples");
  if (table) out += table_csv::geometry_comments(s.table_geom);
  const std::string au = unit_suffix(s.acc_unit), gu = unit_suffix(s.gyr_unit);
  out += "t_s,acc_x_" + au + ",acc_y_" + au + ",acc_z_" + au + ",gyr_x_" + gu + ",gyr_y_" + gu +
         ",gyr_z_" + gu;
  if (s.has_temp) out += ",temp_degc";
  if (table) out += table_csv::header_columns();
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
    if (table) table_csv::append_row(out, s.table[std::size_t(&x - s.samples.data())]);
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
             std::string(why) + " in field " + std::to_string(n + 1) + ": " +
                 quote(p, std::find_if(p, l.e, [](char c) { return is_blank(c) || c == ','; })));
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
  std::size_t long_gap = SIZE_MAX;
  measure_time_quality(f.t, 0.0, &long_gap);
  if (long_gap != SIZE_MAX) {
    const TimeQuality q = measure_time_quality(f.t, 0.0);
    fail(name, f.line[long_gap], long_gap_message(f.t[long_gap] - f.t[long_gap - 1], q));
  }
  return f;
}

}  // namespace

Session parse_imutk(const char *acc, std::size_t acc_size, const std::string &acc_name,
                    const char *gyr, std::size_t gyr_size, const std::string &gyr_name,
                    std::vector<std::size_t> *acc_lines) {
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
  if (acc_lines) acc_lines->clear();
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
      if (acc_lines) acc_lines->push_back(a.line[i]);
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
  s.time = measure_time_quality(s, 0.0);
  return s;
}

Session read_imutk(const std::string &acc_path, const std::string &gyr_path,
                   std::vector<std::size_t> *acc_lines) {
  const std::string a = text::slurp(acc_path);
  const std::string g = text::slurp(gyr_path);
  return parse_imutk(a.data(), a.size(), acc_path, g.data(), g.size(), gyr_path, acc_lines);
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
