// strapcal host — a recorded (or simulated) session: raw samples and temperature.
// Reading and writing live in io/session_csv.{hpp,cpp} (session CSV of docs/formats.md and the
// two-file imu_tk format); other layouts are imported by io/import.{hpp,cpp}.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace sc {

enum class AccUnit { Lsb, Mps2, G };
enum class GyrUnit { Lsb, RadS, Dps };

struct Sample {
  double t_s = 0;
  double acc[3] = {0, 0, 0};  // in Session::acc_unit
  double gyr[3] = {0, 0, 0};  // in Session::gyr_unit
  double temp_degc = 0;
};

// How the recorder's timestamps behaved (io/time_quality.hpp computes it; docs/formats.md,
// "Import", defines every figure). Steps are t[i] - t[i-1]; the nominal step is their median.
struct TimeQuality {
  bool from_rate = false;    // no time column: times made from a stated rate, nothing measured
  double rate_hz = 0;        // 1 / nominal step
  double step_s = 0;         // nominal step (median)
  double jitter_rms_s = 0;   // rms of (step - nominal) over the steps that are not gaps
  double jitter_max_s = 0;   // largest |step - nominal| over the steps that are not gaps
  std::size_t gaps = 0;      // steps longer than 1.5 nominal steps
  double longest_gap_s = 0;  // longest such step (0 without gaps)
  std::size_t dropped = 0;   // samples missing in the gaps: sum of round(step / nominal) - 1
  double max_gap_s = 0;      // the gap limit the reader applied (longer steps are errors)
};

// How raw counts were written by the recorder. Downstream code always sees signed counts: the
// readers convert at import, and these fields only record what was found.
enum class CountEncoding {
  Signed,        // two's complement written as signed numbers (nothing converted)
  OffsetBinary,  // unsigned, zero at 2^(bits-1): bits-wide counts had 2^(bits-1) subtracted
  TwosUnsigned,  // two's complement register values written unsigned: v >= 2^(bits-1) -> v - 2^bits
};

// One row of a rate-table log (docs/formats.md, "Rate-table sessions"): the table's commanded
// rate, right-handed about the table's positive axis, and that axis in the unit's nominal body
// axes (the mounting the operator declared). Axis (0, 0, 0): no mounting declared (the unit is
// being remounted); such rows are not table samples.
struct TableSample {
  double rate_dps = 0;
  double axis[3] = {0, 0, 0};
};
// What is known of the table (session header comments); NaN: not known.
struct TableGeometry {
  // Elevation of the table's positive axis above the local horizontal (90: levelled, axis up)
  // and the heading of its horizontal part (degrees from north towards east).
  double axis_elevation_deg = std::numeric_limits<double>::quiet_NaN();
  double axis_heading_deg = std::numeric_limits<double>::quiet_NaN();
  double lat_deg = std::numeric_limits<double>::quiet_NaN();
  // 1-sigma accuracy of the table's rate (its scale), ppm.
  double rate_accuracy_ppm = std::numeric_limits<double>::quiet_NaN();
};

struct Session {
  AccUnit acc_unit = AccUnit::Lsb;
  GyrUnit gyr_unit = GyrUnit::Lsb;
  bool has_temp = true;  // false for imu_tk input: temperature unknown (taken as T_ref)
  std::vector<Sample> samples;
  std::string source;  // file name(s), for messages and provenance
  // Recorder clock time of t_s = 0, in seconds (e.g. a Unix epoch of 1.7e9 s). Imported files
  // are stored relative to their first sample so that no precision is lost; 0 when the times
  // are used as written.
  double t0_s = 0;
  TimeQuality time;
  CountEncoding acc_encoding = CountEncoding::Signed;
  CountEncoding gyr_encoding = CountEncoding::Signed;
  int acc_bits = 0, gyr_bits = 0;  // width of the counts where known (0: not stated)
  // The autopilot's device ids of the accelerometer and gyro (PX4 ULog sensor_accel /
  // sensor_gyro device_id; 0: unknown). The session CSV keeps them ("# device_id_acc = N"), the
  // fit writes them into its JSON (provenance), `strapcal export` takes them from there.
  std::uint32_t acc_device_id = 0, gyr_device_id = 0;
  // Rate-table sessions: one TableSample per sample (empty otherwise) and the table's geometry.
  std::vector<TableSample> table;
  TableGeometry table_geom;
};

}  // namespace sc
