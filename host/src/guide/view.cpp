// strapcal host — the terminal view of `strapcal record --guide` (view.hpp).
#include "io/constants.hpp"
#include "guide/view.hpp"
#include "io/printf.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace sc::guide {
namespace {

using sc::text::printf_line;

const char *still_word(fit::Still s) {
  switch (s) {
    case fit::Still::Unknown: return "measuring noise";
    case fit::Still::Still: return "STILL";
    case fit::Still::Moving: return "moving";
    case fit::Still::TooFast: return "TOO FAST: near the gyro's range";
  }
  return "?";
}

std::string bar(double frac, int width) {
  if (frac < 0) frac = 0;
  if (frac > 1) frac = 1;
  const int n = static_cast<int>(std::lround(frac * width));
  return "[" + std::string(static_cast<std::size_t>(n), '=') +
         std::string(static_cast<std::size_t>(width - n), '.') + "]";
}

std::string cell(const fit::CubeCell &c, bool next, std::size_t w) {
  std::string s = c.captured ? "[" + c.name + "]" : next ? "(" + c.name + ")" : " " + c.name + " ";
  if (s.size() < w) s += std::string(w - s.size(), ' ');
  return s;
}

// A term's uncertainty in the units a technician reads: the gyro bias in deg/h, the
// accelerometer bias in mg; in raw counts (the gyro's weight not known yet) it is not shown.
std::string term_row(const fit::TermSigma &t) {
  if (!t.determined) return printf_line("  %-22s not determined yet", t.name.c_str());
  if (t.unit.find("lsb") != std::string::npos)
    return printf_line("  %-22s known once the gyro's scale is (after the first turns)",
                       t.name.c_str());
  double k = 1;
  std::string unit = t.unit;
  if (unit == "rad/s") k = 180 / kPi * 3600, unit = "deg/h";
  if (unit == "m/s^2") k = 1e3 / kStandardGravity_mps2, unit = "mg";
  std::string r = printf_line("  %-22s +-%-9.3g %-8s", t.name.c_str(), t.sigma * k, unit.c_str());
  if (t.target > 0) r += printf_line(" target %-9.3g %s", t.target * k, t.met ? "ok" : "not yet");
  return r;
}

}  // namespace

std::string jump_line(const Snapshot &s) {
  return printf_line(
      "! the stream jumped %zu time(s), last at t %.1f s (largest gap %.3g s): samples were "
      "lost between the sensor and this computer; the recording stops",
      s.n_jumps, s.last_jump_t_s, s.largest_jump_s);
}

std::vector<std::string> render_lines(const Snapshot &s, const GuideOptions &o, const ViewInfo &vi,
                                      int width, int height) {
  std::vector<std::string> L;
  const auto &tg = o.verdict.target;
  L.push_back(printf_line("strapcal record --guide  %s -> %s   t %.1f s of %.0f s, %zu samples",
                          vi.port.c_str(), vi.out.c_str(), s.t_s, vi.duration_s, s.n_samples));
  L.push_back("");
  const char *m1 = s.step == Step::InitialRest ? ">" : " ";
  const char *m2 = s.step == Step::Poses ? ">" : " ";
  const char *m3 = s.step == Step::Done ? ">" : " ";
  if (s.step == Step::InitialRest)
    L.push_back(printf_line("%s step 1  initial rest: keep still: %.0f s of %.0f s", m1,
                            s.initial_hold_s, tg.initial_rest_s));
  else if (s.initial_cut_short)
    L.push_back(
        printf_line("%s step 1  initial rest: cut short at %.1f s of %.0f s (the gyro bias "
                    "comes from the poses)",
                    m1, s.initial_hold_s, tg.initial_rest_s));
  else
    L.push_back(printf_line("%s step 1  initial rest: done (%.0f s)", m1, s.initial_hold_s));
  L.push_back(
      printf_line("%s step 2  poses: hold each direction still for %.0f s, then turn to the next",
                  m2, tg.min_hold_s));
  L.push_back(printf_line("%s step 3  %s", m3,
                          s.step == Step::Done ? "done: target met, writing the session"
                                               : "stop when the target is met"));
  L.push_back("");
  const auto &st = s.still;
  if (st.state == fit::Still::Still && s.step != Step::InitialRest)
    L.push_back(printf_line("now: %-8s hold %4.1f s of %.0f s %s", still_word(st.state), st.hold_s,
                            tg.min_hold_s, bar(st.hold_s / tg.min_hold_s, 20).c_str()));
  else
    L.push_back(printf_line("now: %s", still_word(st.state)));
  if (st.state != fit::Still::Unknown)
    L.push_back(
        printf_line("     shaking: accelerometer %.3g x its noise at rest (still below "
                    "%.3g), gyro %.3g x (still below %.3g)",
                    st.acc_stat, st.acc_gate, st.gyr_stat, st.gyr_gate));
  else
    L.push_back("");
  L.push_back("");
  const fit::Verdict *v = s.have_verdict ? s.verdict.get() : nullptr;
  if (v) {
    L.push_back(printf_line("coverage: %zu of 26 directions captured   next: %s", v->n_captured,
                            v->next_text.empty() ? "-" : v->next_text.c_str()));
    std::string faces = "  faces   ", edges1 = "  edges   ", edges2 = "          ",
                corners = "  corners ";
    std::size_t ne = 0;
    for (std::size_t k = 0; k < v->cube.size(); ++k) {
      const auto &c = v->cube[k];
      const bool nx = static_cast<int>(k) == v->next;
      if (c.kind == "face") faces += cell(c, nx, 5);
      if (c.kind == "edge") (ne++ < 6 ? edges1 : edges2) += cell(c, nx, 7);
      if (c.kind == "corner") corners += cell(c, nx, 9);
    }
    L.push_back(faces);
    L.push_back(edges1);
    L.push_back(edges2);
    L.push_back(corners);
    L.push_back("");
    L.push_back(printf_line("verdict: %zu poses of %zu, %zu rests, %zu motions: %s", v->n_poses,
                            tg.min_poses, v->n_rests, v->n_motions,
                            v->target_met ? "TARGET MET" : "target not met yet"));
    for (const auto &t : v->terms) L.push_back(term_row(t));
    for (const auto &m : v->missing) L.push_back("  missing: " + m);
  } else {
    L.push_back("coverage: waiting for the first detection");
  }
  const bool sat_now = s.last_saturation_t_s >= 0 && s.t_s - s.last_saturation_t_s < 3.0;
  if (sat_now || s.temp_warning || s.initial_cut_short || s.n_jumps > 0) L.push_back("");
  if (s.n_jumps > 0) L.push_back(jump_line(s));
  if (sat_now)
    L.push_back(printf_line("! gyro saturated at t %.1f s (%zu times): turn more slowly",
                            s.last_saturation_t_s, s.n_saturation_events));
  if (s.temp_warning)
    L.push_back(printf_line("! temperature span %.2f degC exceeds %.2f degC for one session",
                            s.temp_max_degc - s.temp_min_degc, o.max_temp_span_degc));
  for (auto &l : L)
    if (static_cast<int>(l.size()) > width) l.resize(static_cast<std::size_t>(std::max(width, 0)));
  if (static_cast<int>(L.size()) > height) L.resize(static_cast<std::size_t>(std::max(height, 0)));
  return L;
}

std::vector<std::string> event_lines(const Snapshot *prev, const Snapshot &cur,
                                     const GuideOptions &o) {
  std::vector<std::string> E;
  const auto &tg = o.verdict.target;
  auto at = [&](const std::string &m) { E.push_back(printf_line("t %7.2f s: ", cur.t_s) + m); };
  if (!prev)
    at(printf_line("step 1 initial rest: keep the sensor still for %.0f s", tg.initial_rest_s));
  const Step ps = prev ? prev->step : Step::InitialRest;
  if (ps == Step::InitialRest && cur.step != Step::InitialRest) {
    if (cur.initial_cut_short)
      at(printf_line(
          "initial rest cut short at %.1f s of %.0f s (the gyro bias comes from the poses)",
          cur.initial_hold_s, tg.initial_rest_s));
    else
      at(printf_line("initial rest done (%.1f s)", cur.initial_hold_s));
    at(printf_line("step 2 poses: hold each direction still for %.0f s, then turn to the next",
                   tg.min_hold_s));
  }
  if (!prev || prev->still.state != cur.still.state) at(still_word(cur.still.state));
  const fit::Verdict *v = cur.have_verdict ? cur.verdict.get() : nullptr;
  const fit::Verdict *pv = prev && prev->have_verdict ? prev->verdict.get() : nullptr;
  if (v && v != pv) {
    for (std::size_t k = 0; k < v->cube.size(); ++k)
      if (v->cube[k].captured && !(pv && pv->cube[k].captured))
        at(printf_line("captured %s (%zu of 26)", v->cube[k].name.c_str(), v->n_captured));
    if (!pv || pv->next_text != v->next_text)
      at("next direction: " + (v->next_text.empty() ? std::string("-") : v->next_text));
    if (!pv || pv->summary != v->summary) at("verdict: " + v->summary);
  }
  if (cur.n_saturation_events > (prev ? prev->n_saturation_events : 0))
    at("warning: gyro saturated: turn more slowly");
  if (cur.temp_warning && !(prev && prev->temp_warning))
    at(printf_line("warning: temperature span %.2f degC exceeds %.2f degC",
                   cur.temp_max_degc - cur.temp_min_degc, o.max_temp_span_degc));
  if (cur.n_jumps > (prev ? prev->n_jumps : 0)) at(jump_line(cur).substr(2));
  if (cur.step == Step::Done && ps != Step::Done) at("step 3 done: target met");
  return E;
}

std::string ansi_frame(const std::vector<std::string> &lines, bool clear) {
  std::string f = clear ? "\x1b[H\x1b[2J" : "\x1b[H";
  for (const auto &l : lines) f += l + "\x1b[K\r\n";
  f += "\x1b[J";
  return f;
}

bool ansi_terminal() {
  if (::isatty(STDOUT_FILENO) != 1) return false;
  const char *t = std::getenv("TERM");
  return t != nullptr && *t != '\0' && std::strcmp(t, "dumb") != 0;
}

void terminal_size(int &width, int &height) {
  width = 80;
  height = 24;
  struct winsize ws;
  if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 && ws.ws_row > 0) {
    width = ws.ws_col;
    height = ws.ws_row;
  }
}

}  // namespace sc::guide
