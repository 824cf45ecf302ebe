// strapcal host — sessions from ROS bags (importers/ros_bag.hpp), for importers/log_import.hpp's
// read_log_session and list_log (docs/formats.md, "ROS bags").
//
// The IMU topic: --topic, else the bag's only sensor_msgs Imu topic (several: an error listing
// them). Values: angular_velocity (rad/s) and linear_acceleration (m/s^2) as recorded.
// Time base: header.stamp; when every stamp of the topic is zero, the bag's receive times
// (db3 timestamp, MCAP log_time), and the summary says which. The times must increase.
// Temperature: none unless --temp-topic names a sensor_msgs Temperature topic; each IMU sample
// takes the nearest earlier reading (the last whose time is <= the sample's), on header.stamp
// when both topics have stamps, else on both topics' receive times. IMU samples before the
// first reading are left out (counted in the summary).
#pragma once

#include <string>

#include "importers/log_import.hpp"
#include "io/session.hpp"

namespace sc {

Session ros_bag_session(const std::string &path, const LogOptions &o, std::string *summary);
std::string ros_bag_list(const std::string &path, const LogOptions &o);

}  // namespace sc
