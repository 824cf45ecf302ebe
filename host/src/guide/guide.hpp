// strapcal host — the guided capture behind `strapcal record --guide` (docs/guide.md): the
// samples of the stream go in one by one, a snapshot of what to tell the person holding the
// sensor comes out at every refresh.
//
// Threads: push() and snapshot() belong to the recording thread. A worker thread re-runs the
// detector and the verdict (fit/detect_live.hpp, fit/verdict.hpp) once per update_every_s of
// stream on everything received so far and publishes the result; snapshot() only copies the
// latest result and evaluates the causal stillness gate over the last detector window, so a
// refresh costs O(window + samples since the last refresh) whatever the session's length
// (BENCH guide_refresh_ms). threaded = false runs the update inline in push() (deterministic:
// unit tests).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "fit/detect_live.hpp"
#include "fit/verdict.hpp"
#include "io/session.hpp"

namespace sc::guide {

struct GuideOptions {
  fit::VerdictOptions verdict;
  double gyr_full_scale = 32768;    // gyro range in input units (16-bit counts by default)
  double max_temp_span_degc = 2.0;  // a wider temperature span in one session is warned of
  double update_every_s = 1.0;      // detector + verdict, in stream time
  bool threaded = true;
};

enum class Step { InitialRest, Poses, Done };

struct Snapshot {
  double t_s = 0;  // time of the last sample
  std::size_t n_samples = 0;
  fit::StillnessNow still;
  Step step = Step::InitialRest;
  double initial_hold_s = 0;       // the initial rest so far (or its final length)
  bool initial_cut_short = false;  // the sensor moved before initial_rest_s
  bool have_verdict = false;
  std::shared_ptr<const fit::Verdict> verdict;
  double temp_min_degc = 0, temp_max_degc = 0;
  bool temp_warning = false;
  std::size_t n_saturation_events = 0;
  double last_saturation_t_s = -1;
  // Jumps of the stream's time (samples lost between the device and this computer, or a
  // clock step): a gap of more than kJumpSteps sample steps, or time going backwards.
  std::size_t n_jumps = 0;
  double last_jump_t_s = -1, largest_jump_s = 0;
};

// A gap longer than this many median sample steps is a jump of the stream.
constexpr double kJumpSteps = 5;

class Guide {
 public:
  Guide(const Session &proto, const GuideOptions &o);
  ~Guide();
  Guide(const Guide &) = delete;
  Guide &operator=(const Guide &) = delete;
  void push(const Sample &x);
  Snapshot snapshot();
  // Stops the worker and runs the detector and the verdict on all samples: the verdict
  // `strapcal inspect` gives for the written session. Throws what detect_static throws.
  fit::Verdict finish();
  const GuideOptions &options() const { return opt_; }

 private:
  struct Published {
    std::shared_ptr<const fit::Detection> det;  // pointers: the lock is held for a swap only
    std::shared_ptr<const fit::Verdict> verdict;
    std::size_t seq = 0;
  };
  void worker_loop();
  void update_once(fit::LiveDetector &ld);

  GuideOptions opt_;
  Session proto_;
  // Recording thread.
  fit::StillnessGate gate_;
  Snapshot cur_;
  bool any_sample_ = false;
  double t0_s_ = 0, prev_t_s_ = 0;
  std::vector<double> first_steps_;  // the first steps, for the median step
  double step_s_ = 0;                // median of the first steps (0: not known yet)
  void check_jump(double t_s);
  std::size_t seen_seq_ = 0;
  // Shared with the worker.
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Sample> pending_;
  Published pub_;
  bool stop_ = false;
  std::unique_ptr<fit::LiveDetector> inline_det_;  // threaded == false
  std::unique_ptr<fit::LiveDetector> worker_det_;
  std::thread worker_;
};

}  // namespace sc::guide
