// strapcal host — running gnuplot (SVG terminal) as a subprocess, for the report and
// `strapcal allan --plot`. Data files and the script go to a fresh temporary directory that is
// removed when the Gnuplot object goes away.
#pragma once

#include <string>

namespace sc::report {

class Gnuplot {
 public:
  Gnuplot();  // creates the temporary directory (throws sc::Error)
  ~Gnuplot();
  Gnuplot(const Gnuplot &) = delete;
  Gnuplot &operator=(const Gnuplot &) = delete;

  // Writes `text` to a file in the temporary directory; returns its path, quoted for gnuplot.
  std::string data(const std::string &name, const std::string &text);
  // Runs `gnuplot -d` on `commands` after a `set terminal svg ...; set output ...` header and
  // returns the SVG document. Throws sc::Error if gnuplot is missing ("install the Debian
  // package gnuplot-nox") or fails (its first error line).
  std::string svg(const std::string &commands, int width_px = 900, int height_px = 420);

 private:
  std::string dir_;
  int count_ = 0;
};

// The SVG element of a gnuplot SVG document, ready to be inlined in HTML: the XML prolog
// dropped and every id (and reference to it) prefixed with `prefix`, so that several plots in
// one page do not share ids.
std::string inline_svg(const std::string &svg_document, const std::string &prefix);

// Escapes text for a gnuplot single-quoted string (title, label).
std::string gp_quote(const std::string &s);

}  // namespace sc::report
