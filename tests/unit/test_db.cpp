// The calibration database (host/src/db) on SQLite: a record's round trip (values bit-exact,
// held parameters without sigma), the token that keeps a retried insert from being stored
// twice, the validation that refuses a bad record before anything is written, the URLs that
// cannot be opened, and the arithmetic of `db history`/`db check` (changes in combined sigma)
// and `db repeatability` (scatter over rms sigma) on hand-computed cases. The same schema and
// concurrency suite runs on SQLite and PostgreSQL in tests/db.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "db/analysis.hpp"
#include "db/db.hpp"
#include "expect_error_code.hpp"
#include "io/error.hpp"

namespace {

struct TempDb {
  std::string dir;
  TempDb() {
    char t[] = "/tmp/sc-test-db.XXXXXX";
    dir = mkdtemp(t);
  }
  ~TempDb() { std::system(("rm -rf '" + dir + "'").c_str()); }
  std::string url() const { return "sqlite:" + dir + "/cal.db"; }
};

sc::db::RunRecord rec(const std::string &serial, std::int64_t t, double v, double s) {
  sc::db::RunRecord r;
  r.token = sc::db::make_token();
  r.serial = serial;
  r.session_sha256 = std::string(64, '0');
  r.tool = "strapcal test";
  r.station = "unit";
  r.unix_time = t;
  r.time_utc = sc::db::utc_text(t);
  r.method = "scalar";
  r.params.push_back({"acc.bias.x.c0", "m/s^2", v, s, true});
  r.params.push_back({"acc.bias.y.c0", "m/s^2", 0.1 + 0.1 / 3.0, 0.01, true});
  r.params.push_back({"acc.bias.x.c3", "m/s^2/degC^3", 0, std::nullopt, false});
  return r;
}

TEST(Db, RoundTripBitExact) {
  TempDb t;
  sc::db::Database db(t.url());
  EXPECT_EQ(db.schema_version(), sc::db::kSchemaVersion);
  auto r = rec("U1", 1800000000, -0.0123456789012345678, 1.5e-5);
  r.stats = {{"residuals", {{"g_rms", 1e-4}}}};
  r.image_hex = "0a0b";
  const auto id = db.insert(r);
  EXPECT_GT(id, 0);
  const auto got = db.runs("U1");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, id);
  EXPECT_EQ(got[0].time_utc, "2027-01-15T08:00:00Z");
  EXPECT_EQ(got[0].stats["residuals"]["g_rms"].get<double>(), 1e-4);
  EXPECT_EQ(got[0].image_hex, "0a0b");
  ASSERT_EQ(got[0].params.size(), 3u);  // by name
  EXPECT_EQ(got[0].params[0].name, "acc.bias.x.c0");
  EXPECT_EQ(got[0].params[0].value, -0.0123456789012345678);  // exact: "%.17g" both ways
  EXPECT_EQ(*got[0].params[0].sigma, 1.5e-5);
  EXPECT_EQ(got[0].params[1].name, "acc.bias.x.c3");
  EXPECT_FALSE(got[0].params[1].fitted);
  EXPECT_FALSE(got[0].params[1].sigma.has_value());
  EXPECT_EQ(got[0].params[2].value, 0.1 + 0.1 / 3.0);
  EXPECT_TRUE(db.runs("U2").empty());
  EXPECT_EQ(db.serials(), std::vector<std::string>{"U1"});
}

TEST(Db, SameTokenStoredOnce) {
  TempDb t;
  sc::db::Database db(t.url());
  const auto r = rec("U1", 1800000000, 1, 0.1);
  const auto a = db.insert(r);
  const auto b = db.insert(r);  // a retry after an unclear failure
  EXPECT_EQ(a, b);
  EXPECT_EQ(db.runs("U1").size(), 1u);
}

TEST(Db, InvalidRecordRefusedNothingWritten) {
  TempDb t;
  sc::db::Database db(t.url());
  auto r = rec("", 1800000000, 1, 0.1);
  EXPECT_ERROR_CODE(db.insert(r), sc::ErrorCode::BadInput);  // no serial
  r = rec("has space", 1800000000, 1, 0.1);
  EXPECT_ERROR_CODE(db.insert(r), sc::ErrorCode::BadInput);
  r = rec("U1", 1800000000, NAN, 0.1);
  EXPECT_ERROR_CODE(db.insert(r), sc::ErrorCode::BadInput);
  r = rec("U1", 1800000000, 1, -1);
  EXPECT_ERROR_CODE(db.insert(r), sc::ErrorCode::BadInput);
  r = rec("U1", 1800000000, 1, 0.1);
  r.session_sha256 = "abc";
  EXPECT_ERROR_CODE(db.insert(r), sc::ErrorCode::BadInput);
  r = rec("U1", 1800000000, 1, 0.1);
  r.kind = "guess";
  EXPECT_ERROR_CODE(db.insert(r), sc::ErrorCode::BadInput);
  r = rec("U1", 1800000000, 1, 0.1);
  r.params.push_back(r.params[0]);
  EXPECT_ERROR_CODE(db.insert(r), sc::ErrorCode::BadInput);
  r = rec("U1", 1800000000, 1, 0.1);
  r.params[0].sigma.reset();  // fitted without a sigma
  EXPECT_ERROR_CODE(db.insert(r), sc::ErrorCode::BadInput);
  EXPECT_TRUE(db.runs("U1").empty());
  EXPECT_TRUE(db.runs("").empty());
  // A device operation has no session: an empty hash is fine there.
  r = rec("U1", 1800000000, 1, 0.1);
  r.kind = "read";
  r.session_sha256.clear();
  EXPECT_GT(db.insert(r), 0);
}

TEST(Db, UrlsThatCannotBeOpened) {
  EXPECT_ERROR_CODE(sc::db::Database("mysql://x"), sc::ErrorCode::BadInput);
  EXPECT_ERROR_CODE(sc::db::Database("sqlite:"), sc::ErrorCode::BadInput);
  EXPECT_ERROR_CODE(sc::db::Database("sqlite:/nonexistent-dir-sc/x.db"), sc::ErrorCode::Io);
  // Port 1 on the loopback: nothing listens there, refused at once.
  EXPECT_ERROR_CODE(sc::db::Database("postgresql://sc@127.0.0.1:1/postgres"), sc::ErrorCode::Io);
  EXPECT_EQ(sc::db::redact_url("postgresql://sc:secret@h:5/db"), "postgresql://sc:***@h:5/db");
  EXPECT_EQ(sc::db::redact_url("postgresql://sc@h:5/db"), "postgresql://sc@h:5/db");
}

TEST(Db, ChangesInCombinedSigma) {
  // 0.010 +- 0.003 -> 0.018 +- 0.004: change 0.008 over hypot(0.003, 0.004) = 0.005 -> 1.6.
  const auto a = rec("U1", 1, 0.010, 0.003), b = rec("U1", 2, 0.018, 0.004);
  const auto ch = sc::db::changes(a, b);
  ASSERT_EQ(ch.size(), 2u);  // the held c3 is not compared
  EXPECT_EQ(ch[0].name, "acc.bias.x.c0");
  EXPECT_NEAR(ch[0].sigma_combined, 0.005, 1e-15);
  EXPECT_NEAR(ch[0].z, 1.6, 1e-12);
  EXPECT_EQ(ch[1].z, 0.0);
}

TEST(Db, RepeatabilityRatio) {
  // Values 1, 2, 3 (sample std 1) with sigmas 0.5, 0.5, 0.5 -> ratio 2; the y bias is the same
  // in every run (scatter 0 -> ratio 0).
  std::vector<sc::db::RunRecord> runs = {rec("U1", 1, 1, 0.5), rec("U1", 2, 2, 0.5),
                                         rec("U1", 3, 3, 0.5)};
  const auto r = sc::db::repeatability(runs);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].name, "acc.bias.x.c0");
  EXPECT_NEAR(r[0].mean, 2, 1e-15);
  EXPECT_NEAR(r[0].scatter, 1, 1e-15);
  EXPECT_NEAR(r[0].rms_sigma, 0.5, 1e-15);
  EXPECT_NEAR(r[0].ratio, 2, 1e-12);
  EXPECT_EQ(r[1].ratio, 0);
  EXPECT_NEAR(sc::db::median_ratio(r), 1, 1e-12);
  EXPECT_TRUE(sc::db::repeatability({runs[0]}).empty());
}

}  // namespace
