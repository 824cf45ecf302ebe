// strapcal host — the back ends of db.hpp (sqlite_conn.cpp, pg_conn.cpp) and what they share.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "db/db.hpp"

namespace sc::db {

std::unique_ptr<Connection> connect_sqlite(const std::string &path);
std::unique_ptr<Connection> connect_postgresql(const std::string &uri);

// A double as text that reads back to the same double ("%.17g"); "nan"/"inf" are refused by
// validate() before anything is written.
std::string format_double(double v);

// A cell of a stored row read back as a number or JSON. Text that is not one (a database
// edited by hand, or by another program) is refused with sc::Error (BadInput) naming the row
// and the column (`where`: "runs row 3, column unix_time"), never a bare std::stod message.
std::int64_t cell_int(const Value &v, const std::string &where);
double cell_double(const Value &v, const std::string &where);
nlohmann::json cell_json(const Value &v, const std::string &where);

}  // namespace sc::db
