// strapcal host — the terminal view of `strapcal record --guide` (docs/guide.md).
//
// Plain ANSI, no library: the view only writes (no keys are read, no terminal mode changes), so
// cursor-home, erase-line and erase-below are all it needs, and a process killed mid-refresh
// leaves a usable terminal. ncurses would add a terminal mode to restore and a second screen
// that hides the final state after exit. Resize-safe: the size is read before every frame (a
// changed size clears the screen once) and every line is cut to the width, the frame to the
// height. Without a terminal (stdout not a TTY, or TERM unset or "dumb") the same snapshots are
// turned into one line per event instead.
#pragma once

#include <string>
#include <vector>

#include "guide/guide.hpp"

namespace sc::guide {

struct ViewInfo {
  std::string port, out;
  double duration_s = 0;
};

// The screen as lines of plain text, each at most width characters, at most height lines.
std::vector<std::string> render_lines(const Snapshot &s, const GuideOptions &o, const ViewInfo &vi,
                                      int width, int height);

// The events between two snapshots (prev null: the first), one line each, with the time.
std::vector<std::string> event_lines(const Snapshot *prev, const Snapshot &cur,
                                     const GuideOptions &o);

// The warning of a jump of the stream (Snapshot::n_jumps > 0).
std::string jump_line(const Snapshot &s);

// An ANSI frame of the lines: cursor home (clear first when cleared is true), every line followed
// by erase-to-end-of-line, then erase-below.
std::string ansi_frame(const std::vector<std::string> &lines, bool clear);

// True when stdout is a terminal that understands ANSI (not a pipe, TERM set and not "dumb").
bool ansi_terminal();
// The terminal's size (80 x 24 when unknown).
void terminal_size(int &width, int &height);

}  // namespace sc::guide
