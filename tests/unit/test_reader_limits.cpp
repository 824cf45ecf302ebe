// Issue 27 items 3 and 12: what a file can make the readers do. A compressed chunk claiming
// far more than it can hold (an MCAP zstd chunk of 4 GB in a 4 kB file, a ROS 1 bz2 chunk of
// 0xFFFFFFFF bytes) is refused with its offset before anything is allocated (the old readers
// allocated the claimed size); names from files are escaped before they reach a terminal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "io/error.hpp"
#include "io/files.hpp"
#include "importers/ros_bag.hpp"
#include "io/session_csv.hpp"
#include "io/text_scan.hpp"
#include "io/time_quality.hpp"

namespace {

const std::string kCorpus = std::string(SC_SOURCE_DIR) + "/tests/fuzz/corpus";

std::uint64_t le64(const std::vector<std::uint8_t> &b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t{b[at + i]} << (8 * i);
  return v;
}

std::string error_of(const std::function<void()> &f) {
  try {
    f();
  } catch (const sc::Error &e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReaderLimits, McapChunkClaimingFourGigabytesIsRefused) {
  std::vector<std::uint8_t> m = sc::read_file_bytes(kCorpus + "/mcap/m_zstd.mcap");
  sc::ros::Bag good;
  ASSERT_NO_THROW(sc::ros::read_mcap_bytes(m.data(), m.size(), "m.mcap", good));
  std::size_t pos = 8, chunk = 0;
  while (pos + 9 <= m.size() && m[pos] != 0x06) pos += 9 + le64(m, pos + 1);
  ASSERT_LT(pos + 9, m.size()) << "no chunk in the seed";
  chunk = pos;
  for (int i = 0; i < 8; ++i) m[chunk + 9 + 16 + i] = i < 4 ? 0xFF : 0;  // uncompressed_size
  const std::string e = error_of([&] {
    sc::ros::Bag bag;
    sc::ros::read_mcap_bytes(m.data(), m.size(), "bomb.mcap", bag);
  });
  EXPECT_NE(e.find("bomb.mcap: byte " + std::to_string(chunk) +
                   ": Chunk: uncompressed size "
                   "4294967295 bytes"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("more than 256 times"), std::string::npos) << e;
}

TEST(ReaderLimits, Ros1ChunkOfSizeFFFFFFFFIsRefused) {
  std::vector<std::uint8_t> b = sc::read_file_bytes(kCorpus + "/ros1/b_bz2.bag");
  const char key[] = "\x09\x00\x00\x00size=";
  auto it = std::search(b.begin(), b.end(), key, key + 9);
  ASSERT_NE(it, b.end());
  for (int i = 0; i < 4; ++i) it[9 + i] = 0xFF;
  const std::string e = error_of([&] {
    sc::ros::Bag bag;
    sc::ros::read_ros1_bytes(b.data(), b.size(), "bomb.bag", bag);
  });
  EXPECT_NE(e.find("bomb.bag: byte "), std::string::npos) << e;
  EXPECT_NE(e.find("chunk: uncompressed size 4294967295 bytes"), std::string::npos) << e;
}

TEST(ReaderLimits, ChunkSizeCapIsTheDocumentedRatio) {
  EXPECT_NO_THROW(sc::ros::check_chunk_size(1000 * 256 + 64 * 1024, 1000, "c"));
  EXPECT_THROW(sc::ros::check_chunk_size(1000 * 256 + 64 * 1024 + 1, 1000, "c"), sc::Error);
}

TEST(ReaderLimits, NamesAreEscapedForTheTerminal) {
  EXPECT_EQ(sc::printable("imu\x1b[2J\r\nstrapcal: ok\x7f"),
            "imu\\x1b[2J\\x0d\\x0astrapcal: ok\\x7f");
  EXPECT_EQ(sc::printable("a\nb\x1b", true), "a\nb\\x1b");
  EXPECT_EQ(sc::printable("temp \xc2\xb0"
                          "C"),
            "temp \xc2\xb0"
            "C");  // UTF-8 kept
}

// Found by fuzz_imutk (tests/fuzz/corpus/imutk/crash_time_overflow): a gap of 2e17 s at a
// 0.01 s step overflowed std::lround (signed overflow, UBSan); the count is now capped.
TEST(ReaderLimits, HugeGapCountsAreCapped) {
  const sc::TimeQuality q = sc::measure_time_quality({0.0, 0.01, 0.02, 0.03, 2e17}, 0, nullptr);
  EXPECT_EQ(q.gaps, 1u);
  EXPECT_EQ(q.dropped, static_cast<std::size_t>(1e15));
  EXPECT_NE(sc::long_gap_message(1e300, q).find("about 1e+302 samples missing"), std::string::npos)
      << sc::long_gap_message(1e300, q);
}

// The text readers reserve their samples by the rows the input can hold: a file of empty lines
// gets one sample's room per 12 bytes, not 80 bytes of samples per byte of input.
TEST(ReaderLimits, TextReadersReserveByWhatTheFileCanHold) {
  const std::string newlines(1000000, '\n');
  const char *b = newlines.data();
  EXPECT_EQ(sc::text::rows_upper_bound(b, b + newlines.size()), 1000000u / 12 + 1);
  std::string rows;
  for (int i = 0; i < 100; ++i) rows += "0.01,0.1,0.2,9.8,0.001,0.002,0.003\n";
  EXPECT_EQ(sc::text::rows_upper_bound(rows.data(), rows.data() + rows.size()), 101u);
  // Through the reader: a header, then a megabyte of empty lines, then one row.
  const std::string csv =
      "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s\n" + newlines +
      "0,0,0,9.8,0,0,0\n";
  const sc::Session s = sc::parse_session_csv(csv.data(), csv.size(), "newlines.csv");
  EXPECT_EQ(s.samples.size(), 1u);
  EXPECT_LE(s.samples.capacity(), csv.size() / 12 + 1);
}

}  // namespace
