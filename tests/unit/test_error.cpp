// Error codes and exit statuses (io/error.hpp): the table in README.md ("Exit status") is the
// one the code uses, every code has its own status, and wrappers keep the code they wrap.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "io/error.hpp"
#include "transport/uds_client.hpp"

namespace {

const sc::ErrorCode kAll[] = {sc::ErrorCode::BadInput,      sc::ErrorCode::Internal,
                              sc::ErrorCode::NotObservable, sc::ErrorCode::Rejected,
                              sc::ErrorCode::DeviceRefused, sc::ErrorCode::Io,
                              sc::ErrorCode::Transport};

TEST(ErrorCode, EachCodeHasItsOwnNonZeroStatus) {
  std::set<int> seen;
  for (auto c : kAll) {
    EXPECT_NE(sc::exit_status(c), 0);
    EXPECT_LT(sc::exit_status(c), 126);  // below the shell's own statuses
    EXPECT_TRUE(seen.insert(sc::exit_status(c)).second) << sc::error_code_name(c);
  }
  EXPECT_EQ(sc::Error("x").code(), sc::ErrorCode::BadInput);
  EXPECT_EQ(sc::Error(sc::ErrorCode::Io, "x").code(), sc::ErrorCode::Io);
}

TEST(ErrorCode, TransportErrorsAndNrcsCarryTheirCodes) {
  const sc::transport::TransportError t("no response");
  EXPECT_EQ(t.code(), sc::ErrorCode::Transport);
  const sc::transport::NrcError n(0x27, 0x35, "invalidKey");
  EXPECT_EQ(n.code(), sc::ErrorCode::DeviceRefused);
  try {
    sc::check(SC_ERR_RANGE, "ctx");
    ADD_FAILURE() << "check did not throw";
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::BadInput);
  }
  try {
    sc::check(SC_ERR_ARG, "ctx", sc::ErrorCode::Internal);
    ADD_FAILURE() << "check did not throw";
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::Internal);
  }
}

// README.md documents the table; a status or a name that drifts fails here.
TEST(ErrorCode, ReadmeTableMatchesTheCode) {
  std::ifstream in(std::string(SC_SOURCE_DIR) + "/README.md");
  ASSERT_TRUE(in) << "README.md not found";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const auto at = text.find("### Exit status");
  ASSERT_NE(at, std::string::npos);
  const std::regex row(R"(\n\| (\d+) \| ([a-zA-Z/ ]+) \|)");
  std::map<int, std::string> table;
  const std::string section = text.substr(at, text.find("\n## ", at) - at);
  for (std::sregex_iterator it(section.begin(), section.end(), row), end; it != end; ++it)
    table[std::stoi((*it)[1])] = (*it)[2];
  ASSERT_EQ(table.size(), 1u + std::size(kAll));
  EXPECT_EQ(table[0], "success");
  for (auto c : kAll) EXPECT_EQ(table[sc::exit_status(c)], sc::error_code_name(c));
}

}  // namespace
