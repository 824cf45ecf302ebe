// strapcal host — the six-face protocol's front end (internal to fit/faces*.cpp): the static
// intervals' means, the faces and the full turns found in a session (faces.hpp for the rules).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "fit/detect.hpp"
#include "io/session.hpp"

namespace sc::fit::faces_detail {

// A static interval of the detector with its means (input units).
struct Stat {
  std::size_t first = 0, last = 0;
  double n = 0;
  Eigen::Vector3d ra = Eigen::Vector3d::Zero(), rg = Eigen::Vector3d::Zero();
  double temp = 0;
  int face = -1;  // 0..5: +x, -x, +y, -y, +z, -z up
};

// A full turn between two static intervals of one face.
struct Turn {
  int before = 0, after = 0;  // indices into Analysis::st
  std::size_t a = 0, b = 0;   // integration from sample a to sample b
  Eigen::Vector3d v_raw =
      Eigen::Vector3d::Zero();  // integral of (r_g - local bias), input units * s
  double T = 0;                 // s
  int axis = 0, sign = 1;
  bool saturated = false;
};

struct Analysis {
  std::vector<Stat> st;
  std::vector<Turn> turns;
  Eigen::Vector3d coarse_bias = Eigen::Vector3d::Zero();  // accelerometer, input units
  int face_count[6] = {0, 0, 0, 0, 0, 0};
  int n_other = 0;  // static intervals that are not a face
  std::string why;  // empty: the protocol matches
};

// Faces and turns of a session; Analysis::why is empty when the protocol matches.
Analysis analyse(const Session &s, const Detection &det);

}  // namespace sc::fit::faces_detail
