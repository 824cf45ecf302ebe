// strapcal host — reading and writing sessions (docs/formats.md).
//
// Session CSV: `#` comment lines anywhere, one header row, then one row per sample:
//   t_s,acc_x_<u>,acc_y_<u>,acc_z_<u>,gyr_x_<v>,gyr_y_<v>,gyr_z_<v>[,temp_degc]
// with <u> in {lsb, mps2, g} (one unit for the three acc columns) and <v> in {lsb, rad_s, dps}.
// Columns may come in any order; each must appear exactly once; temp_degc is optional (without
// it the session has has_temp = false). Fields are separated by ',' with optional blanks around
// them; CRLF line ends are accepted.
//
// The reader is strict: every problem below throws sc::Error with ONE line of the form
//   "<file>:<line>: <problem>"
// - the file is empty / has no header / has no data rows
// - an unknown column, a unit that is not in the lists above, a missing or repeated column,
//   mixed units within a triad
// - a row with too few or too many fields (a truncated row), an empty field, text that is not
//   a number, NaN or infinity
// - a timestamp that does not increase (repeated or out of order)
// - a gap longer than the limit of io/time_quality.hpp (by default the longer of 0.1 s and 5
//   median steps); shorter gaps are accepted and counted in Session::time
// Nothing is returned on error. A comment "# t0_s = <number>" before the header sets
// Session::t0_s (the recorder clock time of t_s = 0; the writer emits it when t0_s != 0). A
// UTF-8 byte order mark at the start is skipped. Parsing works on the file's bytes in memory with
// std::from_chars (a 1-hour 1 kHz session, 3.6 M rows, reads in about a second).
//
// imu_tk two-file format: one file per sensor, one sample per line `t x y z` (blank or tab
// separated; time in seconds, raw counts; the same gap policy). The two files are matched by
// timestamp: each accelerometer sample is paired with the gyro sample whose time differs from it by
// at most half the median accelerometer period (the rows of both files are read in order, a merge,
// no search). Samples of either file that lie before the other file's first or after its last
// sample are dropped (recorders start the two streams at slightly different times); an
// unmatched sample between them is an error naming the file and line. The session takes the
// accelerometer timestamps, units Lsb/Lsb, has_temp = false and temp_degc = NaN (the fit must
// use T_ref and must not feed NaN to the compensation).
#pragma once

#include <cstddef>
#include <string>

#include "io/constants.hpp"
#include "io/session.hpp"

namespace sc {

// Unit suffixes as they appear in the column names ("lsb", "mps2", "g", "rad_s", "dps").
const char *unit_suffix(AccUnit u);
const char *unit_suffix(GyrUnit u);
// Physical value of one unit of a column: m/s^2 per unit (Mps2: 1, G: kStandardGravity_mps2) and
// rad/s per unit (RadS: 1, Dps: pi/180). Lsb columns have no physical factor: throws sc::Error.
double acc_unit_to_mps2(AccUnit u);
double gyr_unit_to_rad_s(GyrUnit u);

// Reads a session CSV file (see above). Session::source is set to `path`. max_gap_s: the gap
// limit (<= 0: the default of io/time_quality.hpp).
Session read_session_csv(const std::string &path, double max_gap_s = 0);
// The same on a buffer (tests, fuzzing); `name` is used in messages and as Session::source.
Session parse_session_csv(const char *data, std::size_t size, const std::string &name,
                          double max_gap_s = 0);

// Writes a session CSV atomically (io/files.hpp). Every number is written with the shortest
// text that reads back to the same double (std::to_chars), so a write/read round trip is exact.
// `comment` (may be multi-line) is written first as `# ` lines. temp_degc is written only when
// s.has_temp. Throws sc::Error on a non-finite value (the reader would reject it) or a time
// that does not increase.
void write_session_csv(const std::string &path, const Session &s, const std::string &comment = "");
// The text write_session_csv writes.
std::string session_csv_text(const Session &s, const std::string &comment = "");

// Reads the imu_tk two-file format (see above).
// The counts are as written (importers/import.hpp convert_counts detects and removes an
// offset-binary or unsigned encoding); *acc_lines (if given) receives the accelerometer file's line
// of each sample.
Session read_imutk(const std::string &acc_path, const std::string &gyr_path,
                   std::vector<std::size_t> *acc_lines = nullptr);
// The same on buffers.
Session parse_imutk(const char *acc, std::size_t acc_size, const std::string &acc_name,
                    const char *gyr, std::size_t gyr_size, const std::string &gyr_name,
                    std::vector<std::size_t> *acc_lines = nullptr);
// Writes the two imu_tk files (counts: requires Lsb units). For tests and interchange.
void write_imutk(const std::string &acc_path, const std::string &gyr_path, const Session &s);

}  // namespace sc
