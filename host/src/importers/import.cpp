// strapcal host — import of foreign IMU recordings (import.hpp, docs/formats.md "Import").
#include "importers/import.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include "io/error.hpp"
#include "io/session_csv.hpp"
#include "io/time_quality.hpp"

namespace sc {

using text::fail;
using text::Line;
using text::quote;
using text::Sep;

namespace {

// ---- column names -------------------------------------------------------------------------------

enum Slot { kT = 0, kAx, kAy, kAz, kGx, kGy, kGz, kTemp, kSlots, kSkip = -1 };
const char *const kSlotBase[kSlots] = {"t",     "acc_x", "acc_y", "acc_z",
                                       "gyr_x", "gyr_y", "gyr_z", "temp_degc"};

struct Column {
  int slot = kSkip;
  double time_div = 1;  // t_s 1, t_ms 1e3, t_us 1e6, t_ns 1e9
  int unit = 0;         // AccUnit / GyrUnit as int
};

// One name -> Column; false if the name is not one of ours.
bool column_of(const std::string &n, Column &c) {
  c = Column{};
  if (n == "-") return true;
  static const std::pair<const char *, double> kTimes[] = {
      {"t_s", 1.0}, {"t_ms", 1e3}, {"t_us", 1e6}, {"t_ns", 1e9}};
  for (const auto &t : kTimes)
    if (n == t.first) {
      c.slot = kT;
      c.time_div = t.second;
      return true;
    }
  if (n == "temp_degc") {
    c.slot = kTemp;
    return true;
  }
  if (n.size() < 7 || (n.compare(0, 4, "acc_") != 0 && n.compare(0, 4, "gyr_") != 0) ||
      n[4] < 'x' || n[4] > 'z' || n[5] != '_')
    return false;
  const std::string u = n.substr(6);
  const bool acc = n[0] == 'a';
  c.slot = (acc ? kAx : kGx) + (n[4] - 'x');
  if (acc) {
    if (u == "lsb")
      c.unit = int(AccUnit::Lsb);
    else if (u == "mps2")
      c.unit = int(AccUnit::Mps2);
    else if (u == "g")
      c.unit = int(AccUnit::G);
    else
      return false;
  } else {
    if (u == "lsb")
      c.unit = int(GyrUnit::Lsb);
    else if (u == "rad_s")
      c.unit = int(GyrUnit::RadS);
    else if (u == "dps")
      c.unit = int(GyrUnit::Dps);
    else
      return false;
  }
  return true;
}

const char kNames[] =
    "t_s, t_ms, t_us, t_ns, acc_{x,y,z}_{lsb,mps2,g}, gyr_{x,y,z}_{lsb,rad_s,dps}, temp_degc, "
    "- (skip)";

// Checks a complete column list; `where` prefixes the message ("--columns" or "<file>:<line>").
std::vector<Column> resolve(const std::vector<std::string> &names, const std::string &where) {
  std::vector<Column> cols;
  int slot_seen[kSlots] = {0};
  int acc_unit = -1, gyr_unit = -1;
  for (const auto &n : names) {
    Column c;
    if (!column_of(n, c))
      throw Error(where + ": unknown column " + quote(n) + " (names: " + kNames +
                  (where == "--columns" ? ")" : "; or name the file's columns with --columns)"));
    if (c.slot != kSkip) {
      if (slot_seen[c.slot]++)
        throw Error(where + ": " +
                    (c.slot == kT ? std::string("more than one time column")
                                  : "repeated column " + quote(n)));
      int &u = (c.slot >= kAx && c.slot <= kAz) ? acc_unit : gyr_unit;
      if (c.slot >= kAx && c.slot <= kGz) {
        if (u >= 0 && u != c.unit)
          throw Error(where + ": column " + quote(n) + ": the " +
                      (c.slot <= kAz ? "accelerometer" : "gyro") + " columns mix units");
        u = c.unit;
      }
    }
    cols.push_back(c);
  }
  for (int k = kAx; k <= kGz; ++k)
    if (!slot_seen[k])
      throw Error(where + ": missing column " + kSlotBase[k] + "_<unit> (acc and gyro need all " +
                  "three axes)");
  return cols;
}

// ---- detection ----------------------------------------------------------------------------------

struct Cand {
  Line l;
  std::size_t lineno;
};

// A row of the data as far as the layout detection is concerned: two or more fields, more than
// half of them numbers (a status or text column may be among them; the columns used are checked
// row by row later). A header or a "key,value" metadata line is not.
bool data_like(const std::vector<Line> &f) {
  std::size_t num = 0;
  for (const Line &x : f) {
    double v = 0;
    const char *why = nullptr;
    num += text::parse_field(x.b, x.e, v, why);
  }
  return f.size() >= 2 && 2 * num > f.size();
}

struct Layout {
  Sep sep = Sep::Comma;
  std::size_t fields = 0;
  std::size_t data_start = 0;  // index into the candidates
  std::size_t block = 0;       // rows of numbers ending the sample
};

Layout detect_layout(const std::vector<Cand> &cand, const std::string &name) {
  Layout best;
  std::vector<Line> f;
  for (Sep s : {Sep::Tab, Sep::Semicolon, Sep::Comma, Sep::Blanks}) {
    // Walk back from the last candidate while rows are numbers with one field count.
    std::size_t k = cand.size(), count = 0;
    while (k > 0) {
      text::split(cand[k - 1].l, s, f);
      if ((count && f.size() != count) || !data_like(f)) break;
      count = f.size();
      --k;
    }
    const std::size_t block = cand.size() - k;
    if (block > best.block) best = Layout{s, count, k, block};
  }
  if (best.block == 0)
    fail(name, cand.back().lineno,
         "no rows of numbers: under no separator (tab, semicolon, comma, blanks) does this line "
         "split into two or more fields, mostly numbers: " +
             quote(cand.back().l.b, cand.back().l.e));
  return best;
}

// ---- time ---------------------------------------------------------------------------------------

// A time as integer part + fraction (same sign), so that differences of epoch times are exact.
struct TimeVal {
  long long ip = 0;
  double frac = 0;
};

bool parse_time(const char *b, const char *e, TimeVal &t, const char *&why) {
  double v = 0;
  if (!text::parse_field(b, e, v, why)) return false;
  while (b < e && text::is_blank(*b)) ++b;
  while (e > b && text::is_blank(e[-1])) --e;
  const char *dot = std::find(b, e, '.');
  const bool plain = std::find_if(b, e, [](char c) { return c == 'e' || c == 'E'; }) == e;
  const char *ib = (*b == '+' || *b == '-') ? b + 1 : b;
  if (plain && dot - ib <= 18) {
    long long ip = 0;
    if (dot > ib) std::from_chars(ib, dot, ip);
    double fr = 0;
    if (dot < e && e - dot > 1) std::from_chars(dot, e, fr);
    t.ip = *b == '-' ? -ip : ip;
    t.frac = *b == '-' ? -fr : fr;
    return true;
  }
  if (!(std::abs(v) < 9e18)) {
    why = "time out of range";
    return false;
  }
  t.ip = static_cast<long long>(v);
  t.frac = v - static_cast<double>(t.ip);
  return true;
}

// ---- counts -------------------------------------------------------------------------------------

double median_of(std::vector<double> v) {
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

}  // namespace

EncodingGuess guess_encoding(const std::vector<double> &values3, double tol, int bits) {
  EncodingGuess g;
  const std::size_t n = values3.size() / 3;
  if (n == 0) return g;
  double vmax = 0;
  for (double v : values3) {
    if (v < 0 || v != std::floor(v)) return g;
    vmax = std::max(vmax, v);
  }
  g.unsigned_ints = true;
  double med[3];
  for (std::size_t k = 0; k < 3; ++k) {
    std::vector<double> a(n);
    for (std::size_t i = 0; i < n; ++i) a[i] = values3[3 * i + k];
    med[k] = median_of(std::move(a));
  }
  static const int kWidths[] = {8, 10, 12, 14, 16, 18, 20, 24, 32};
  for (int w : kWidths) {
    if (bits > 0 && w != bits) continue;
    const double full = std::ldexp(1.0, w), half = full / 2;
    if (!(vmax < full)) continue;
    bool offset = true, twos = true, wrapped = false;
    for (double m : med) {
      offset = offset && std::abs(m - half) <= tol * half;
      const double mw = m >= half ? m - full : m;
      wrapped = wrapped || m >= half;
      twos = twos && std::abs(mw) <= tol * half;
    }
    if (offset) return {CountEncoding::OffsetBinary, w, true};
    if (twos && wrapped) return {CountEncoding::TwosUnsigned, w, true};
    return g;  // the smallest width that holds the values decides
  }
  return g;
}

std::string describe_encoding(CountEncoding e, int bits) {
  const std::string b = std::to_string(bits);
  switch (e) {
    case CountEncoding::Signed:
      return bits > 0 ? "two's complement, " + b + " bits (as written)"
                      : "signed (as written, nothing converted)";
    case CountEncoding::OffsetBinary:
      return "offset binary, " + b + " bits (" + text::fmt_num(std::ldexp(1.0, bits - 1)) +
             " subtracted)";
    case CountEncoding::TwosUnsigned:
      return "two's complement written unsigned, " + b +
             " bits (values >= " + text::fmt_num(std::ldexp(1.0, bits - 1)) + " had " +
             text::fmt_num(std::ldexp(1.0, bits)) + " subtracted)";
  }
  return "?";
}

std::vector<std::string> parse_column_list(const std::string &spec) {
  std::vector<std::string> names;
  std::string cur;
  for (char c : spec + ",") {
    if (c == ',' || text::is_blank(c)) {
      if (!cur.empty()) names.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (names.empty()) throw Error("--columns: empty list");
  resolve(names, "--columns");
  return names;
}

namespace {

std::vector<double> triad_values(const Session &s, bool acc) {
  std::vector<double> v(3 * s.samples.size());
  for (std::size_t i = 0; i < s.samples.size(); ++i)
    for (int k = 0; k < 3; ++k)
      v[3 * i + std::size_t(k)] = acc ? s.samples[i].acc[k] : s.samples[i].gyr[k];
  return v;
}

// The encoding of one triad under an explicit --encoding.
EncodingGuess explicit_encoding(const Session &s, bool acc, const ImportOptions &o,
                                const std::string &name) {
  if (o.encoding == EncodingChoice::Twos)
    return {o.bits > 0 ? CountEncoding::TwosUnsigned : CountEncoding::Signed, o.bits, false};
  if (o.bits > 0) return {CountEncoding::OffsetBinary, o.bits, false};
  const EncodingGuess g = guess_encoding(triad_values(s, acc), 1.0);
  if (g.encoding != CountEncoding::OffsetBinary)
    throw Error(name + ": --encoding offset: the " + (acc ? "accelerometer" : "gyro") +
                " counts are not unsigned integers centred in a usual width: give --bits");
  return g;
}

// Checks every count of a triad against the width, then converts it to signed counts.
void apply_encoding(Session &s, bool acc, EncodingGuess g, const std::vector<std::size_t> &lines,
                    const std::string &name) {
  const int bits = g.bits;
  const double full = bits > 0 ? std::ldexp(1.0, bits) : 0, half = full / 2;
  for (std::size_t i = 0; i < s.samples.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      double &x = acc ? s.samples[i].acc[k] : s.samples[i].gyr[k];
      if (bits > 0) {
        const bool ok = g.encoding == CountEncoding::OffsetBinary   ? (x >= 0 && x < full)
                        : g.encoding == CountEncoding::TwosUnsigned ? (x >= -half && x < full)
                                                                    : (x >= -half && x < half);
        if (!ok)
          fail(name, lines[i],
               std::string(acc ? "accelerometer" : "gyro") + " count " + text::fmt_num(x) +
                   " (axis " + char('x' + k) + ") does not fit " +
                   describe_encoding(g.encoding, bits));
      }
      if (g.encoding == CountEncoding::OffsetBinary)
        x -= half;
      else if (g.encoding == CountEncoding::TwosUnsigned && x >= half)
        x -= full;
    }
  (acc ? s.acc_encoding : s.gyr_encoding) = g.encoding;
  (acc ? s.acc_bits : s.gyr_bits) = bits;
}

// Auto detection over both triads. The gyro (near zero rate at rest) is the strong witness; the
// accelerometer alone is ambiguous (a pose with every axis up reads all-positive), so a
// non-signed guess from it alone is an error asking for --encoding, and the two must agree.
void auto_encoding(Session &s, const ImportOptions &o, const std::vector<std::size_t> &lines,
                   const std::string &name) {
  const bool acc_lsb = s.acc_unit == AccUnit::Lsb, gyr_lsb = s.gyr_unit == GyrUnit::Lsb;
  EncodingGuess ga, gg;
  if (acc_lsb) ga = guess_encoding(triad_values(s, true), 0.75, o.bits);
  if (gyr_lsb) gg = guess_encoding(triad_values(s, false), 0.25, o.bits);
  const auto looks = [](const EncodingGuess &g) { return describe_encoding(g.encoding, g.bits); };
  if (acc_lsb && gyr_lsb && ga.encoding != gg.encoding) {
    // Two's complement written unsigned with nothing to wrap in one triad (all its values
    // non-negative) is the one benign disagreement: that triad needs no conversion.
    const bool benign = (ga.encoding == CountEncoding::TwosUnsigned &&
                         gg.encoding == CountEncoding::Signed && gg.unsigned_ints) ||
                        (gg.encoding == CountEncoding::TwosUnsigned &&
                         ga.encoding == CountEncoding::Signed && ga.unsigned_ints);
    if (!benign)
      throw Error(name + ": the accelerometer counts look like " + looks(ga) +
                  " but the gyro counts like " + looks(gg) + ": give --encoding and --bits");
  }
  if (acc_lsb && !gyr_lsb && ga.encoding != CountEncoding::Signed)
    throw Error(name + ": the accelerometer counts look like " + looks(ga) +
                ", but without gyro counts that cannot be told from a pose with every axis up: "
                "give --encoding offset|twos");
  if (o.bits > 0) {
    if (ga.encoding == CountEncoding::Signed) ga.bits = o.bits;
    if (gg.encoding == CountEncoding::Signed) gg.bits = o.bits;
  }
  if (gyr_lsb) apply_encoding(s, false, gg, lines, name);
  if (acc_lsb) apply_encoding(s, true, ga, lines, name);
}

// 3. The header (the line above the data when it is not a data row; its names into rep) and
// the metadata lines above it (counted in rep), each checked to be neither data nor a header.
std::vector<std::string> read_header(const std::vector<Cand> &cand, const Layout &lay,
                                     long skip_lines, ImportReport &rep, const std::string &name) {
  std::size_t above = lay.data_start;  // candidates above the data
  std::vector<Line> f;
  std::vector<std::string> header_names;
  if (above > 0) {
    text::split(cand[above - 1].l, lay.sep, f);
    if (f.size() == lay.fields && !data_like(f)) {
      rep.header_line = cand[above - 1].lineno;
      for (const Line &x : f) header_names.emplace_back(x.b, x.e);
      rep.header_names = header_names;
      --above;
    }
  }
  if (above > 0 && skip_lines >= 0)
    fail(name, cand[0].lineno,
         "neither the header nor a data row (after --skip-lines " + std::to_string(skip_lines) +
             "): " + quote(cand[0].l.b, cand[0].l.e));
  for (std::size_t k = above; k-- > 0;) {
    text::split(cand[k].l, lay.sep, f);
    if (f.size() == lay.fields && data_like(f)) {
      // Rows of numbers above: the data block was interrupted by the line after this one.
      const Cand &x = cand[k + 1];
      fail(name, x.lineno,
           "not a row of " + std::to_string(lay.fields) + " numbers (" + text::sep_name(lay.sep) +
               " separated) among the data rows: " + quote(x.l.b, x.l.e));
    }
  }
  for (std::size_t k = 0; k < above; ++k) {
    text::split(cand[k].l, lay.sep, f);
    if (f.size() == lay.fields)
      fail(name, cand[k].lineno,
           "cannot tell metadata from the header: this line above the data has its " +
               std::to_string(lay.fields) +
               " fields too (a second header row?); give --skip-lines N to skip the lines above "
               "the header");
  }
  rep.metadata_lines += above;
  return header_names;
}

}  // namespace

Session import_session(const char *data, std::size_t size, const std::string &name,
                       const ImportOptions &o, ImportReport *report) {
  ImportReport rep;
  if (size == 0) fail(name, 1, "empty file");
  if (!(o.rate_hz >= 0) || !std::isfinite(o.rate_hz))
    throw Error("--rate must be a positive rate in Hz");
  if (o.bits < 0 || o.bits > 32) throw Error("--bits must be within 1..32");
  // 1. Lines: skip, then the detection sample.
  text::LineReader lr(data, size);
  Line l{};
  for (long k = 0; k < o.skip_lines && lr.next(l); ++k) {
  }
  if (o.skip_lines > 0) rep.metadata_lines = std::size_t(o.skip_lines);
  std::vector<Cand> cand;
  {
    text::LineReader peek = lr;
    while (cand.size() < kDetectLines && peek.next(l))
      if (!text::is_comment(l) && !text::is_empty_line(l)) cand.push_back({l, peek.lineno()});
  }
  if (cand.empty())
    fail(name, std::max<std::size_t>(lr.lineno(), 1),
         "empty file (no rows after the skipped lines)");
  // 2. Separator and data block.
  const Layout lay = detect_layout(cand, name);
  rep.sep = lay.sep;
  rep.file_columns = lay.fields;
  rep.first_data_line = cand[lay.data_start].lineno;
  // 3. Header and metadata.
  const std::vector<std::string> header_names = read_header(cand, lay, o.skip_lines, rep, name);
  std::vector<Line> f;
  // 4. Columns.
  std::vector<Column> cols;
  if (!o.columns.empty()) {
    if (o.columns.size() != lay.fields)
      fail(name, rep.first_data_line,
           "the file has " + std::to_string(lay.fields) + " columns (" + text::sep_name(lay.sep) +
               " separated), --columns lists " + std::to_string(o.columns.size()) +
               ": name every column, - for one to skip");
    cols = resolve(o.columns, "--columns");
    rep.columns = o.columns;
  } else {
    if (!rep.header_line)
      fail(name, rep.first_data_line,
           "no header row: name the file's columns with --columns (docs/formats.md, Import)");
    cols = resolve(header_names, name + ":" + std::to_string(rep.header_line));
    rep.columns = header_names;
  }
  int slot_col[kSlots];
  std::fill(std::begin(slot_col), std::end(slot_col), -1);
  for (std::size_t c = 0; c < cols.size(); ++c)
    if (cols[c].slot != kSkip) slot_col[cols[c].slot] = int(c);
  const bool has_time = slot_col[kT] >= 0;
  if (has_time && o.rate_hz > 0)
    throw Error(name + ": --rate and a time column (" + rep.columns[std::size_t(slot_col[kT])] +
                ") exclude each other: name the time column - to use --rate");
  if (!has_time && !(o.rate_hz > 0))
    throw Error(name + ": no time column: give --rate HZ (or name the time column in --columns)");
  if (has_time) rep.time_column = rep.columns[std::size_t(slot_col[kT])];
  Session s;
  s.source = name;
  s.acc_unit = static_cast<AccUnit>(cols[std::size_t(slot_col[kAx])].unit);
  s.gyr_unit = static_cast<GyrUnit>(cols[std::size_t(slot_col[kGx])].unit);
  s.has_temp = slot_col[kTemp] >= 0;
  const double time_div = has_time ? cols[std::size_t(slot_col[kT])].time_div : 1.0;

  // 5. Rows.
  while (lr.lineno() + 1 < rep.first_data_line && lr.next(l)) {
  }
  std::vector<std::size_t> lines;
  s.samples.reserve(text::rows_upper_bound(lr.pos(), lr.end()));
  lines.reserve(s.samples.capacity());
  TimeVal t0{}, tv{};
  double prev_t = -std::numeric_limits<double>::infinity();
  while (lr.next(l)) {
    if (text::is_comment(l) || text::is_empty_line(l)) continue;
    const std::size_t line = lr.lineno();
    text::split(l, lay.sep, f);
    if (f.size() < lay.fields)
      fail(name, line,
           "truncated row: " + std::to_string(f.size()) + " of " + std::to_string(lay.fields) +
               " fields");
    if (f.size() > lay.fields)
      fail(name, line,
           "too many fields (" + std::to_string(f.size()) + ", expected " +
               std::to_string(lay.fields) + " as in line " + std::to_string(rep.first_data_line) +
               ")");
    Sample smp;
    smp.temp_degc = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const int slot = cols[c].slot;
      if (slot == kSkip) continue;
      const char *why = nullptr;
      double v = 0;
      const bool ok = slot == kT ? parse_time(f[c].b, f[c].e, tv, why)
                                 : text::parse_field(f[c].b, f[c].e, v, why);
      if (!ok)
        fail(name, line,
             std::string(why) + " in field " + std::to_string(c + 1) + " (" + rep.columns[c] +
                 "): " + quote(f[c].b, f[c].e));
      if (slot >= kAx && slot <= kAz) smp.acc[slot - kAx] = v;
      if (slot >= kGx && slot <= kGz) smp.gyr[slot - kGx] = v;
      if (slot == kTemp) smp.temp_degc = v;
    }
    if (has_time) {
      if (s.samples.empty()) t0 = tv;
      smp.t_s = (static_cast<double>(tv.ip - t0.ip) + (tv.frac - t0.frac)) / time_div;
      if (smp.t_s == prev_t)
        fail(name, line, "repeated timestamp t = " + text::fmt_num(smp.t_s) + " s after the first");
      if (smp.t_s < prev_t)
        fail(name, line,
             "timestamps not sorted: t = " + text::fmt_num(smp.t_s) + " s after " +
                 text::fmt_num(prev_t) + " s (relative to the first)");
      prev_t = smp.t_s;
    } else {
      smp.t_s = static_cast<double>(s.samples.size()) / o.rate_hz;
    }
    s.samples.push_back(smp);
    lines.push_back(line);
  }
  if (s.samples.empty()) fail(name, rep.first_data_line, "no data rows");
  if (has_time) {
    s.t0_s = (static_cast<double>(t0.ip) + t0.frac) / time_div;
    std::size_t long_gap = SIZE_MAX;
    s.time = measure_time_quality(s, o.max_gap_s, &long_gap);
    if (long_gap != SIZE_MAX)
      fail(name, lines[long_gap],
           long_gap_message(s.samples[long_gap].t_s - s.samples[long_gap - 1].t_s, s.time));
  } else {
    s.time = stated_rate_quality(o.rate_hz);
  }
  // 6. Counts.
  convert_counts(s, o, lines, name);
  if (report) *report = rep;
  return s;
}

void convert_counts(Session &s, const ImportOptions &o, const std::vector<std::size_t> &lines,
                    const std::string &name) {
  const bool acc_lsb = s.acc_unit == AccUnit::Lsb, gyr_lsb = s.gyr_unit == GyrUnit::Lsb;
  if (!acc_lsb && !gyr_lsb && (o.encoding != EncodingChoice::Auto || o.bits > 0))
    throw Error(name + ": --encoding and --bits apply to counts (lsb columns); this file has none");
  if (o.encoding == EncodingChoice::Auto) {
    auto_encoding(s, o, lines, name);
  } else {
    if (gyr_lsb) apply_encoding(s, false, explicit_encoding(s, false, o, name), lines, name);
    if (acc_lsb) apply_encoding(s, true, explicit_encoding(s, true, o, name), lines, name);
  }
}

Session import_session_file(const std::string &path, const ImportOptions &o, ImportReport *report) {
  const std::string bytes = text::slurp(path);
  return import_session(bytes.data(), bytes.size(), path, o, report);
}

std::string describe_import(const Session &s, const ImportReport &r) {
  std::string out = s.source + ": " + std::to_string(s.samples.size()) + " samples, " +
                    text::sep_name(r.sep) + " separated, " + std::to_string(r.file_columns) +
                    " columns, ";
  out +=
      r.header_line ? "header at line " + std::to_string(r.header_line) : std::string("no header");
  out += ", " + std::to_string(r.metadata_lines) + " metadata line" +
         (r.metadata_lines == 1 ? "" : "s") + " skipped, data from line " +
         std::to_string(r.first_data_line) + "\n  columns:";
  for (std::size_t c = 0; c < r.columns.size(); ++c) {
    out += " ";
    // The header's name next to ours, so that the mapping can be checked at a glance.
    if (c < r.header_names.size() && r.header_names[c] != r.columns[c])
      out += quote(r.header_names[c]) + "=";
    out += r.columns[c];
  }
  out += "\n  time: ";
  if (r.time_column.empty())
    out += "none (--rate)";
  else {
    char t0[40];
    const auto e = std::to_chars(t0, t0 + sizeof t0, s.t0_s, std::chars_format::fixed);
    out += r.time_column + ", first sample at " + std::string(t0, e.ptr) +
           " s on the recorder's clock, times stored relative to it";
  }
  out += "\n  " + describe(s.time);
  if (s.acc_unit == AccUnit::Lsb)
    out += "\n  accelerometer counts: " + describe_encoding(s.acc_encoding, s.acc_bits);
  if (s.gyr_unit == GyrUnit::Lsb)
    out += "\n  gyro counts: " + describe_encoding(s.gyr_encoding, s.gyr_bits);
  out += "\n  units: acc " + std::string(unit_suffix(s.acc_unit)) + ", gyr " +
         unit_suffix(s.gyr_unit) + (s.has_temp ? ", temperature degC" : ", no temperature");
  return out + "\n";
}

}  // namespace sc
