// strapcal host — rate-table columns of the session CSV (session_table.hpp; docs/formats.md).
#include "io/session_table.hpp"

#include <charconv>
#include <cmath>
#include <cstring>

#include "io/error.hpp"
#include "io/text_scan.hpp"

namespace sc::table_csv {

const char *const kColumnName[kColumns] = {"table_rate_dps", "table_axis_x", "table_axis_y",
                                           "table_axis_z"};

namespace {

// A declared axis is a unit vector written with a few digits: |a| within this of 1.
constexpr double kAxisNormTol = 1e-3;
// No laboratory table turns faster than this; a larger value is a unit mix-up (rpm, rad/s).
constexpr double kMaxRateDps = 1e5;

void append_num(std::string &out, double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

int column_index(const std::string &col) {
  for (int k = 0; k < kColumns; ++k)
    if (col == kColumnName[k]) return k;
  return -1;
}

bool geometry_comment(const char *b, const char *e, TableGeometry &g, const std::string &name,
                      std::size_t line) {
  while (b < e && (text::is_blank(*b) || *b == '#')) ++b;
  struct Key {
    const char *key;
    double *slot;
    double lo, hi;
  };
  const Key keys[] = {{"table_axis_elevation_deg", &g.axis_elevation_deg, -90, 90},
                      {"table_axis_heading_deg", &g.axis_heading_deg, -360, 360},
                      {"table_lat_deg", &g.lat_deg, -90, 90},
                      {"table_rate_accuracy_ppm", &g.rate_accuracy_ppm, 0, 1e6}};
  for (const Key &k : keys) {
    const std::size_t n = std::strlen(k.key);
    if (std::size_t(e - b) <= n || std::memcmp(b, k.key, n) != 0) continue;
    const char *c = b + n;
    while (c < e && text::is_blank(*c)) ++c;
    if (c == e || *c != '=') continue;
    double v = 0;
    const char *why = nullptr;
    if (!text::parse_field(c + 1, e, v, why))
      text::fail(name, line, std::string(k.key) + ": " + (why ? why : "not a number"));
    if (!(v >= k.lo && v <= k.hi))
      text::fail(name, line,
                 std::string(k.key) + " = " + text::fmt_num(v) + " is outside " +
                     text::fmt_num(k.lo) + ".." + text::fmt_num(k.hi));
    *k.slot = v;
    return true;
  }
  return false;
}

TableSample row(const double vals[kColumns], const int field[kColumns], const std::string &name,
                std::size_t line) {
  TableSample t;
  t.rate_dps = vals[0];
  if (!(std::fabs(t.rate_dps) <= kMaxRateDps))
    text::fail(name, line,
               "field " + std::to_string(field[0]) + " (table_rate_dps): " +
                   text::fmt_num(t.rate_dps) + " deg/s is not a table rate (|rate| <= 1e5 deg/s)");
  double n2 = 0;
  for (int k = 0; k < 3; ++k) {
    t.axis[k] = vals[1 + k];
    n2 += t.axis[k] * t.axis[k];
  }
  if (n2 != 0 && std::fabs(std::sqrt(n2) - 1.0) > kAxisNormTol) {
    int worst = 1;  // name the column farthest from a unit vector's component range
    for (int k = 2; k <= 3; ++k)
      if (std::fabs(vals[k]) > std::fabs(vals[worst])) worst = k;
    text::fail(name, line,
               "field " + std::to_string(field[worst]) + " (" + kColumnName[worst] +
                   "): the table axis (" + text::fmt_num(vals[1]) + ", " + text::fmt_num(vals[2]) +
                   ", " + text::fmt_num(vals[3]) +
                   ") is not a unit vector (nor 0,0,0 for no mounting declared)");
  }
  if (n2 == 0 && t.rate_dps != 0)
    text::fail(name, line,
               "field " + std::to_string(field[0]) +
                   " (table_rate_dps): the table turns but no mounting is declared (axis 0,0,0)");
  return t;
}

std::string geometry_comments(const TableGeometry &g) {
  std::string out;
  auto put = [&](const char *key, double v) {
    if (!std::isfinite(v)) return;
    out += "# ";
    out += key;
    out += " = ";
    append_num(out, v);
    out += '\n';
  };
  put("table_axis_elevation_deg", g.axis_elevation_deg);
  put("table_axis_heading_deg", g.axis_heading_deg);
  put("table_lat_deg", g.lat_deg);
  put("table_rate_accuracy_ppm", g.rate_accuracy_ppm);
  return out;
}

std::string header_columns() {
  std::string out;
  for (const char *c : kColumnName) {
    out += ',';
    out += c;
  }
  return out;
}

void append_row(std::string &out, const TableSample &t) {
  out += ',';
  append_num(out, t.rate_dps);
  for (int k = 0; k < 3; ++k) {
    out += ',';
    append_num(out, t.axis[k]);
  }
}

}  // namespace sc::table_csv
