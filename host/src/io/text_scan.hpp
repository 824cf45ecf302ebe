// strapcal host — the small scanning layer shared by the text readers (session CSV, imu_tk,
// import): lines of an in-memory buffer, comment/blank tests, numbers with std::from_chars, and
// the pieces of an error message (`<file>:<line>: <problem>`, quoted fields of bounded length).
// Internal to io/: the formats' rules are in session_csv.hpp and import.hpp.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace sc::text {

inline bool is_blank(char c) { return c == ' ' || c == '\t'; }

// One line of the buffer: [b, e) without the line end ("\n" or "\r\n").
struct Line {
  const char *b;
  const char *e;
};

// Walks the lines of a buffer. A UTF-8 byte order mark (EF BB BF) at the very start of the
// buffer is skipped (spreadsheet programs write one), so it never becomes part of a column name.
class LineReader {
 public:
  LineReader(const char *data, std::size_t size);
  // Next line; false at the end. lineno() is the 1-based number of the line returned.
  bool next(Line &l);
  std::size_t lineno() const { return lineno_; }
  // The bytes not yet returned (for a reserve() estimate).
  const char *pos() const { return p_; }
  const char *end() const { return end_; }

 private:
  const char *p_;
  const char *end_;
  std::size_t lineno_ = 0;
};

// How many sample rows [b, e) can hold, for a reserve(): its line ends, but no more than one row
// per kMinRowBytes (six one-digit numbers and their separators), so that a file of empty lines
// cannot make a reader reserve 80 bytes of samples per byte of input (the bound is then about
// 7 bytes per input byte, and a real row is 30 or more bytes).
constexpr std::size_t kMinRowBytes = 12;
std::size_t rows_upper_bound(const char *b, const char *e);

bool is_empty_line(const Line &l);
// First non-blank character is '#'.
bool is_comment(const Line &l);

// Throws sc::Error("<name>:<line>: <what>").
[[noreturn]] void fail(const std::string &name, std::size_t line, const std::string &what);

// Numbers in messages: 9 significant digits (enough to tell neighbouring timestamps apart at
// 1 MHz over a day, short enough to read).
std::string fmt_num(double v);

// A field for an error message, in double quotes: at most kQuoteMax bytes of it, bytes outside
// printable ASCII written as \xNN, and, when cut, the total length appended (`"abc..." (52 MB
// line)` must never be printed whole).
constexpr std::size_t kQuoteMax = 80;
std::string quote(const char *b, const char *e);
inline std::string quote(const std::string &s) { return quote(s.data(), s.data() + s.size()); }

// Field separators. Blanks: fields separated by runs of blanks (spaces or tabs), leading and
// trailing blanks ignored. The others: exactly one separator character between two fields,
// blanks around a field ignored (for Tab: spaces only).
enum class Sep { Comma, Semicolon, Tab, Blanks };
const char *sep_name(Sep s);
// Is c the end of a field under separator s (a blank always ends a number)?
inline bool ends_field(char c, Sep s) {
  switch (s) {
    case Sep::Comma: return c == ',' || is_blank(c);
    case Sep::Semicolon: return c == ';' || is_blank(c);
    case Sep::Tab:
    case Sep::Blanks: return is_blank(c);
  }
  return false;
}
inline char sep_char(Sep s) {
  switch (s) {
    case Sep::Comma: return ',';
    case Sep::Semicolon: return ';';
    case Sep::Tab: return '\t';
    case Sep::Blanks: return ' ';
  }
  return ' ';
}

// Splits a line into fields [b, e) (blanks around each trimmed). Under Blanks, empty fields do
// not exist; under the others an empty field is returned as an empty range.
void split(const Line &l, Sep s, std::vector<Line> &fields);

// Parses one number starting at p (after leading blanks), ending where ends_field() says or at
// the line end. Integers of up to 15 digits (raw counts) take a fast exact path; everything else
// goes through std::from_chars (correctly rounded). Returns the position after the number, or
// nullptr with `why` set ("empty field", "not a number", "NaN or infinity", "number out of
// range").
const char *parse_number(const char *p, const char *e, double &out, const char *&why,
                         Sep sep = Sep::Comma);
// The whole field [b, e) is one number (blanks around allowed).
bool parse_field(const char *b, const char *e, double &out, const char *&why);
// The whole field [b, e) is an integer of at most 18 digits with an optional sign (exact).
bool parse_int64(const char *b, const char *e, long long &out);

// Blanks trimmed from both ends.
std::string trim(const char *b, const char *e);

// Median of the steps t[i] - t[i-1] (0 for fewer than two times).
double median_step(const std::vector<double> &t);

// The whole file in one buffer (fstat + read). Throws sc::Error naming the file.
std::string slurp(const std::string &path);

}  // namespace sc::text
