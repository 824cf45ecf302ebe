// strapcal host — import of IMU recordings in the layouts loggers write (docs/formats.md,
// "Import"): any separator, a header or none, metadata lines above it, columns named by the
// user, extra columns skipped, epoch or relative times or none (a stated rate), and raw counts in
// any encoding. The result is an ordinary Session (signed counts or physical units, times
// relative to the first sample), which `strapcal import` writes as a session CSV.
//
// Rules, in the order they apply:
// 1. Lines: `#` comment lines and blank lines are ignored anywhere; a UTF-8 BOM is skipped;
//    --skip-lines N drops the first N physical lines before anything else is looked at.
// 2. Separator: of tab, semicolon, comma and runs of blanks, the one under which the most of the
//    first kDetectLines content lines, up to the last of them, are data-like rows with one same
//    field count; ties go in that order. A data-like row has two or more fields, more than half
//    of them numbers (so a text status column does not hide the data; the columns used are
//    checked row by row). The data-like rows that end the sample form the data block; its first
//    line is the first data row.
// 3. Header: the line just above the first data row when it has the same field count and is not
//    data-like. Lines above the header (or above the data without a header) are metadata:
//    skipped and counted, unless one of them has the data's field count too (a second header
//    row?): that is ambiguous and an error asking for --skip-lines. With --skip-lines, only the
//    header may stand between the skipped lines and the data.
// 4. Columns: --columns names every column of the file, in order, with the session CSV's names
//    (t_s, t_ms, t_us, t_ns, acc_{x,y,z}_{lsb,mps2,g}, gyr_{x,y,z}_{lsb,rad_s,dps},
//    temp_degc) or `-` for a column to skip (it is not parsed at all). Without --columns the
//    header must use those names. The three axes of a triad share one unit; acc and gyr are
//    required; one time column at most; temperature optional.
// 5. Time: a time column is made relative to its first value (integer part and fraction apart,
//    so an epoch of 1.7e9 s or 1.7e18 ns loses nothing), kept in Session::t0_s. Without a time
//    column --rate HZ is required (t = i / rate). Times must increase; gaps follow the policy of
//    io/time_quality.hpp (--max-gap-s sets the limit).
// 6. Counts (lsb triads only): see CountEncoding in session.hpp and detect_encoding below.
// Every problem is one sc::Error "<file>:<line>: <problem>" (option errors "<file>: ...").
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "io/session.hpp"
#include "io/text_scan.hpp"

namespace sc {

// Lines looked at to find the separator, the header and the metadata.
constexpr std::size_t kDetectLines = 200;

enum class EncodingChoice { Auto, Twos, Offset };

struct ImportOptions {
  std::vector<std::string> columns;  // empty: the header's names
  double rate_hz = 0;                // > 0: no time column, t = i / rate_hz
  long skip_lines = -1;              // < 0: metadata detected
  EncodingChoice encoding = EncodingChoice::Auto;
  int bits = 0;          // 0: detected (offset), as written (twos)
  double max_gap_s = 0;  // <= 0: the default gap limit
};

// What the importer found, for the summary.
struct ImportReport {
  text::Sep sep = text::Sep::Comma;
  std::size_t metadata_lines = 0;  // lines skipped above the header / data (--skip-lines too)
  std::size_t header_line = 0;     // 0: no header
  std::vector<std::string> header_names;  // the header's fields as written (empty: none)
  std::size_t first_data_line = 0;        // 1-based
  std::size_t file_columns = 0;
  std::vector<std::string> columns;  // one per file column, "-" for skipped
  std::string time_column;           // "" with --rate
};

// Splits and checks a --columns list ("acc_x_lsb,acc_y_lsb,-,..."; commas or blanks). Throws
// sc::Error "--columns: ..." for an unknown name, a repeat, a missing axis or mixed units.
std::vector<std::string> parse_column_list(const std::string &spec);

// Imports a buffer; `name` is used in messages and as Session::source.
Session import_session(const char *data, std::size_t size, const std::string &name,
                       const ImportOptions &o, ImportReport *report = nullptr);
// Imports a file.
Session import_session_file(const std::string &path, const ImportOptions &o,
                            ImportReport *report = nullptr);

// Step 6 alone, for a session another reader made with counts in it (the imu_tk pair): the
// explicit --encoding/--bits of `o`, or detection (Auto); the counts become signed in place and
// Session::{acc,gyr}_{encoding,bits} say what was found. lines[i]: the file line of sample i
// (messages name `name` and that line).
void convert_counts(Session &s, const ImportOptions &o, const std::vector<std::size_t> &lines,
                    const std::string &name);

// Count encoding of one triad, as decided from its values (all samples, three axes).
struct EncodingGuess {
  CountEncoding encoding = CountEncoding::Signed;
  int bits = 0;
  bool unsigned_ints = false;  // every value a non-negative integer
};
// Detection (docs/formats.md): values that are not all integers, or any negative value, are
// Signed. Otherwise, for the smallest width n of {8, 10, 12, 14, 16, 18, 20, 24, 32} (or the
// given one) with every value below 2^n: OffsetBinary when every axis's median lies within
// `tol` * 2^(n-1) of 2^(n-1); TwosUnsigned when every axis's median, wrapped, lies within `tol`
// * 2^(n-1) of 0 and at least one needed the wrap; else Signed. tol is 0.25 for a gyro (at rest
// near zero rate: a bias beyond a quarter of full scale is not a gyro) and 0.75 for an
// accelerometer (one axis carries up to 1 g, half the range of a +-2 g part).
EncodingGuess guess_encoding(const std::vector<double> &values3, double tol, int bits = 0);

// "offset binary, 16 bits (32768 subtracted)", "signed (as written)", ...
std::string describe_encoding(CountEncoding e, int bits);
// The import summary: separator, header, metadata, columns, counts, time quality (lines).
std::string describe_import(const Session &s, const ImportReport &r);

}  // namespace sc
