// strapcal host — the back ends of db.hpp (sqlite_conn.cpp, pg_conn.cpp) and what they share.
#pragma once

#include <memory>
#include <string>

#include "db/db.hpp"

namespace sc::db {

std::unique_ptr<Connection> connect_sqlite(const std::string &path);
std::unique_ptr<Connection> connect_postgresql(const std::string &uri);

// A double as text that reads back to the same double ("%.17g"); "nan"/"inf" are refused by
// validate() before anything is written.
std::string format_double(double v);

}  // namespace sc::db
