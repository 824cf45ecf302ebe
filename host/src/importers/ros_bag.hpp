// strapcal host — ROS bag readers: rosbag2 with the SQLite3 storage (.db3, through Debian's
// libsqlite3: the format is an SQLite database, tables topics and messages) and MCAP (hand-written
// record reader, chunks decompressed with Debian's libzstd / liblz4: no MCAP library is packaged
// for C++ in Debian) and ROS 1 bags of format 2.0 (hand-written, ros_bag1.cpp; bz2 chunks with
// libbz2, lz4 with liblz4). docs/formats.md, "ROS bags".
//
// A bag is one file (.db3: SQLite magic "SQLite format 3\0"; .mcap: magic 89 "MCAP0" 0d 0a) or a
// rosbag2 directory (metadata.yaml and one or more .db3 or .mcap files: read in the order of the
// split index in their names, bag_0, bag_1, ...). Every topic is counted; the messages of the
// sensor_msgs Imu and Temperature topics are decoded (importers/ros_msgs.hpp), each topic's
// messages in the order of their receive time (db3 timestamp, MCAP log_time; stable, so equal times
// keep the file's order), as rosbag2's and the Python readers' default order is.
//
// MCAP records read: Header, Schema, Channel, Message, Chunk (compression "", "zstd", "lz4";
// the uncompressed CRC32 checked when it is not 0), DataEnd, Footer and the closing magic;
// MessageIndex, ChunkIndex, Attachment(Index), Statistics, Metadata(Index), SummaryOffset and
// unknown opcodes are skipped after their length is checked (the summary section is not needed:
// the data section is read from the start). Errors name the file, the byte offset and the
// record ("bag.mcap: byte 1234: Chunk: truncated ..."; inside a chunk: "chunk at byte N,
// byte M of its records: ..."). db3: the SQLite header's page count against the file size (a
// truncated file is refused with its offset before SQLite reads it); SQLite's own errors name
// the table and the row id.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "importers/ros_msgs.hpp"

namespace sc::ros {

enum class BagKind { None, Db3, Mcap, Ros1 };

// What `path` is: a .db3, .mcap or ROS 1 .bag file (by magic: "#ROSBAG V2.0\n" for ROS 1), or
// a rosbag2 directory holding .db3 or .mcap files.
BagKind detect_bag(const std::string &path);

struct Topic {
  std::string name, type;  // e.g. /imu, sensor_msgs/msg/Imu
  std::string encoding;    // cdr (ROS 2), ros1 (ROS 1 bags)
  std::size_t messages = 0;
  std::int64_t first_ns = 0, last_ns = 0;  // receive times
  std::vector<ImuMsg> imu;                 // the messages of an Imu topic
  std::vector<TempMsg> temp;               // the messages of a Temperature topic
};

struct Bag {
  std::string name;                // the path given
  std::string format;              // "ROS 2 bag (SQLite3)", "MCAP (profile ros2)"
  std::vector<std::string> files;  // the files read
  std::vector<Topic> topics;       // in order of first appearance
};

// Reads a bag (file or directory). Throws sc::Error naming the file, offset and record.
Bag read_bag(const std::string &path);

// For the readers: the topic of that name and type (added if new), and one message of it
// (counted; decoded when it is an Imu or Temperature topic in encoding cdr or ros1). `where` names
// the message for errors (file, offset or row); it is called only when one is thrown.
std::size_t topic_index(Bag &bag, const std::string &name, const std::string &type,
                        const std::string &encoding);
void add_message(Topic &t, std::int64_t recv_ns, const std::uint8_t *data, std::size_t size,
                 const std::function<std::string()> &where);

// A compressed chunk (MCAP zstd/lz4, ROS 1 bz2/lz4) says how large it is uncompressed; the
// buffer for it is allocated only when that size is within what the chunk can hold:
// at most kMaxChunkRatio times its compressed size, plus kChunkSlack bytes (IMU messages
// compress 3-20 times; 256 leaves a wide margin), so a 131 kB file cannot ask for 4 GB.
// Throws sc::Error (`where` names the chunk and its offset) when the claim is larger.
constexpr std::uint64_t kMaxChunkRatio = 256;
constexpr std::uint64_t kChunkSlack = 64 * 1024;
void check_chunk_size(std::uint64_t uncompressed, std::uint64_t compressed,
                      const std::string &where);

// The parts: one file each.
void read_db3_file(const std::string &path, Bag &bag);
void read_mcap_bytes(const std::uint8_t *data, std::size_t size, const std::string &name, Bag &bag);
bool has_ros1_magic(const std::uint8_t *data, std::size_t size);
// ROS 1 bag format 2.0 (ros_bag1.cpp): topics' encoding is "ros1" (ROS 1 serialization).
void read_ros1_bytes(const std::uint8_t *data, std::size_t size, const std::string &name, Bag &bag);

}  // namespace sc::ros
