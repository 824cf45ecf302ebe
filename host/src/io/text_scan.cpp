// strapcal host — shared scanning helpers of the text readers (text_scan.hpp).
#include "io/text_scan.hpp"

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

#include "io/error.hpp"
#include "io/read_digest.hpp"

namespace sc::text {

LineReader::LineReader(const char *data, std::size_t size) : p_(data), end_(data + size) {
  if (size >= 3 && static_cast<unsigned char>(data[0]) == 0xEF &&
      static_cast<unsigned char>(data[1]) == 0xBB && static_cast<unsigned char>(data[2]) == 0xBF)
    p_ += 3;
}

bool LineReader::next(Line &l) {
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

std::size_t rows_upper_bound(const char *b, const char *e) {
  const auto bytes = static_cast<std::size_t>(e - b);
  const auto ends = static_cast<std::size_t>(std::count(b, e, '\n'));
  return std::min(ends, bytes / kMinRowBytes) + 1;
}

bool is_empty_line(const Line &l) {
  for (const char *c = l.b; c < l.e; ++c)
    if (!is_blank(*c)) return false;
  return true;
}

bool is_comment(const Line &l) {
  const char *c = l.b;
  while (c < l.e && is_blank(*c)) ++c;
  return c < l.e && *c == '#';
}

void fail(const std::string &name, std::size_t line, const std::string &what) {
  throw Error(name + ":" + std::to_string(line) + ": " + what);
}

std::string fmt_num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string quote(const char *b, const char *e) {
  const std::size_t n = std::size_t(e - b);
  std::string out = "\"";
  const char *stop = b + std::min(n, kQuoteMax);
  for (const char *c = b; c < stop; ++c) {
    const auto u = static_cast<unsigned char>(*c);
    if (u >= 0x20 && u < 0x7F && u != '"' && u != '\\') {
      out += *c;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", u);
      out += buf;
    }
  }
  out += '"';
  if (n > kQuoteMax) {
    out.insert(out.size() - 1, "...");
    out += " (" + std::to_string(n) + " bytes)";
  }
  return out;
}

const char *sep_name(Sep s) {
  switch (s) {
    case Sep::Comma: return "comma";
    case Sep::Semicolon: return "semicolon";
    case Sep::Tab: return "tab";
    case Sep::Blanks: return "blanks";
  }
  return "?";
}

void split(const Line &l, Sep s, std::vector<Line> &fields) {
  fields.clear();
  if (s == Sep::Blanks) {
    const char *p = l.b;
    while (true) {
      while (p < l.e && is_blank(*p)) ++p;
      if (p == l.e) return;
      const char *q = p;
      while (q < l.e && !is_blank(*q)) ++q;
      fields.push_back({p, q});
      p = q;
    }
  }
  const char c = sep_char(s);
  const bool tab = s == Sep::Tab;
  const char *p = l.b;
  while (true) {
    const char *q = static_cast<const char *>(std::memchr(p, c, std::size_t(l.e - p)));
    const char *fe = q ? q : l.e;
    const char *b = p, *e = fe;
    while (b < e && (tab ? *b == ' ' : is_blank(*b))) ++b;
    while (e > b && (tab ? e[-1] == ' ' : is_blank(e[-1]))) --e;
    fields.push_back({b, e});
    if (!q) return;
    p = q + 1;
  }
}

const char *parse_number(const char *p, const char *e, double &out, const char *&why, Sep sep) {
  while (p < e && is_blank(*p)) ++p;
  if (p == e || (sep != Sep::Blanks && *p == sep_char(sep))) {
    why = "empty field";
    return nullptr;
  }
  const char *s = p;
  bool neg = false;
  if (*s == '-' || *s == '+') {
    neg = *s == '-';
    ++s;
  }
  // Fast path: [-+]digits[.digits] with at most 15 digits, followed by a field end or the line
  // end. v < 10^15 < 2^53 and 10^k (k <= 15) are exact doubles, so v / 10^k is the correctly
  // rounded value, the one std::from_chars gives (Clinger's fast path); anything else
  // (exponents, longer mantissas) goes to std::from_chars.
  {
    static constexpr double kPow10[16] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                          1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
    const char *d = s;
    std::int64_t v = 0;
    int digits = 0, frac = 0;
    while (d < e && digits < 16 && *d >= '0' && *d <= '9') v = v * 10 + (*d++ - '0'), ++digits;
    if (d < e && *d == '.' && digits < 16) {
      ++d;
      while (d < e && digits < 16 && *d >= '0' && *d <= '9')
        v = v * 10 + (*d++ - '0'), ++digits, ++frac;
    }
    if (digits > 0 && digits < 16 && (d == e || ends_field(*d, sep))) {
      const double m = static_cast<double>(v) / kPow10[frac];
      out = neg ? -m : m;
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
  if (t < e && !ends_field(*t, sep)) {
    why = "not a number";
    return nullptr;
  }
  return t;
}

bool parse_field(const char *b, const char *e, double &out, const char *&why) {
  while (e > b && is_blank(e[-1])) --e;
  const char *q = parse_number(b, e, out, why, Sep::Blanks);
  if (!q) return false;
  if (q != e) {
    why = "not a number";
    return false;
  }
  return true;
}

bool parse_int64(const char *b, const char *e, long long &out) {
  while (b < e && is_blank(*b)) ++b;
  while (e > b && is_blank(e[-1])) --e;
  bool neg = false;
  if (b < e && (*b == '-' || *b == '+')) {
    neg = *b == '-';
    ++b;
  }
  if (b == e || e - b > 18) return false;
  long long v = 0;
  for (const char *c = b; c < e; ++c) {
    if (*c < '0' || *c > '9') return false;
    v = v * 10 + (*c - '0');
  }
  out = neg ? -v : v;
  return true;
}

std::string trim(const char *b, const char *e) {
  while (b < e && is_blank(*b)) ++b;
  while (e > b && is_blank(e[-1])) --e;
  return std::string(b, e);
}

double median_step(const std::vector<double> &t) {
  std::vector<double> d;
  d.reserve(t.size() > 0 ? t.size() - 1 : 0);
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  if (d.empty()) return 0.0;
  const std::size_t mid = d.size() / 2;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(mid), d.end());
  return d[mid];
}

std::string slurp(const std::string &path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(sc::ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  std::string buf;
  const bool have_st = ::fstat(fd, &st) == 0;
  if (have_st && st.st_size > 0) buf.reserve(std::size_t(st.st_size));
  char chunk[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw Error(sc::ErrorCode::Io, path + ": read error: " + std::strerror(e));
    }
    if (n == 0) break;
    buf.append(chunk, std::size_t(n));
  }
  ::close(fd);
  if (have_st) note_read_digest(path, st, buf.data(), buf.size());  // io/files.hpp
  return buf;
}

}  // namespace sc::text
