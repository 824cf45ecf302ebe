// strapcal host — the rate-table columns and header comments of the session CSV
// (docs/formats.md, "Rate-table sessions"), used by io/session_csv.cpp.
//
// Columns (optional, all four or none): table_rate_dps (the commanded table rate, right-handed
// about the table's positive axis) and table_axis_x, table_axis_y, table_axis_z (that axis in the
// unit's nominal body axes: a unit vector, or 0,0,0 while no mounting is declared). Comments
// before the header: "# table_axis_elevation_deg = E", "# table_axis_heading_deg = H",
// "# table_lat_deg = L", "# table_rate_accuracy_ppm = P" (Session::table_geom).
#pragma once

#include <cstddef>
#include <string>

#include "io/session.hpp"

namespace sc::table_csv {

constexpr int kColumns = 4;
extern const char *const kColumnName[kColumns];  // "table_rate_dps", "table_axis_x", ...

// Index 0..3 of a table column name, -1 for any other name.
int column_index(const std::string &col);

// Reads a "# table_<key> = <number>" comment into g; false when the line is not one of them.
// A known key with a value out of its range throws sc::Error "<name>:<line>: ...".
bool geometry_comment(const char *b, const char *e, TableGeometry &g, const std::string &name,
                      std::size_t line);

// Checks one row's table values (vals in the order of kColumnName); throws sc::Error
// "<name>:<line>: ..." naming the column (field number `field[k]`, 1-based) of a bad value.
TableSample row(const double vals[kColumns], const int field[kColumns], const std::string &name,
                std::size_t line);

// The header comments for g (only the known values, "# " prefixed lines) and the column names
// (",table_rate_dps,..."), and one row's values (",r,x,y,z"), for the writer.
std::string geometry_comments(const TableGeometry &g);
std::string header_columns();
void append_row(std::string &out, const TableSample &t);

}  // namespace sc::table_csv
